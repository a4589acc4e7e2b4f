// DCMTK set-up: the decoders are registered once per process and the data
// dictionary is checked (a wrong DCMDICTPATH gives an empty one silently).
#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "dcmtk/config/osconfig.h"  // first, as DCMTK wants
#include "dcmtk/dcmdata/dcdicent.h"
#include "dcmtk/dcmdata/dcdict.h"
#include "dcmtk/dcmdata/dcfilefo.h"
#include "dcmtk/dcmdata/dcistrma.h"
#include "dcmtk/dcmdata/dcistrmz.h"
#include "dcmtk/dcmdata/dcrledrg.h"
#include "dcmtk/dcmdata/dcvr.h"
#include "dcmtk/dcmjpeg/djdecode.h"
#include "dcmtk/dcmjpls/djdecode.h"
#include "dcmtk/oflog/oflog.h"

#include <zlib.h>

#include "formats/dicom/dicom.h"

namespace volio::dicom {

namespace {
// Values longer than this stay in the file until they are used (pixel data):
// opening a file or scanning a folder allocates no pixel memory.
constexpr Uint32 kLazyBytes = 4096;

// The registrations live until exit; undone there so that leak checkers see
// a clean process.
void teardown() {
    DJLSDecoderRegistration::cleanup();
    DJDecoderRegistration::cleanup();
    DcmRLEDecoderRegistration::cleanup();
}

// The bytes of a memory source as a DCMTK stream that, like a file stream, can
// make a factory for its current position: DCMTK then skips over long values
// (which checks that the bytes are there) instead of allocating what their
// length fields claim. DCMTK's buffer stream has no factory, so every value was
// allocated in full before it was read, whatever length a forged header gave.
class SpanProducer final : public DcmProducer {
public:
    explicit SpanProducer(std::span<const std::byte> bytes) : bytes_(bytes) {}
    void rebase(std::span<const std::byte> bytes) {
        bytes_ = bytes;
        at_ = 0;
    }
    std::span<const std::byte> bytes() const { return bytes_; }
    std::span<const std::byte> peek_rest() const { return bytes_.subspan(at_); }
    OFBool good() const override { return OFTrue; }
    OFCondition status() const override { return EC_Normal; }
    OFBool eos() override { return at_ == bytes_.size(); }
    offile_off_t avail() override { return static_cast<offile_off_t>(bytes_.size() - at_); }
    offile_off_t read(void* buf, offile_off_t n) override {
        const std::size_t k = take(n);
        if (k) std::memcpy(buf, bytes_.data() + at_, k);
        at_ += k;
        return static_cast<offile_off_t>(k);
    }
    offile_off_t skip(offile_off_t n) override {
        const std::size_t k = take(n);
        at_ += k;
        return static_cast<offile_off_t>(k);
    }
    void putback(offile_off_t n) override { at_ -= std::min(at_, static_cast<std::size_t>(std::max<offile_off_t>(n, 0))); }

private:
    std::size_t take(offile_off_t n) const {
        return n <= 0 ? 0 : std::min(bytes_.size() - at_, static_cast<std::size_t>(n));
    }
    std::span<const std::byte> bytes_;
    std::size_t at_ = 0;
};

using Inflated = std::shared_ptr<const std::vector<std::byte>>;

// Deflated datasets decode to at most this much (DICOM lengths are 32-bit).
constexpr std::uint64_t kMaxInflated = std::uint64_t{1} << 32;

// The raw deflate stream `in` (or, with dcmZlibExpectRFC1950Encoding, a zlib one) decoded.
Result<std::vector<std::byte>> inflate_all(std::span<const std::byte> in) {
    z_stream z{};
    if (inflateInit2(&z, dcmZlibExpectRFC1950Encoding.get() ? MAX_WBITS : -MAX_WBITS) != Z_OK)
        return make_error(Errc::internal, "", std::nullopt, "zlib: cannot start inflating");
    std::vector<std::byte> out;
    z.next_in = reinterpret_cast<Bytef*>(const_cast<std::byte*>(in.data()));
    z.avail_in = static_cast<uInt>(in.size());  // dataset bytes of a file under 4 GiB
    int rc = Z_OK;
    while (rc == Z_OK) {
        if (out.size() >= kMaxInflated) break;
        const std::size_t had = out.size();
        out.resize(std::min<std::uint64_t>(kMaxInflated, std::max<std::size_t>(4 * in.size(), 2 * had + 65536)));
        z.next_out = reinterpret_cast<Bytef*>(out.data() + had);
        z.avail_out = static_cast<uInt>(out.size() - had);
        rc = inflate(&z, Z_NO_FLUSH);
        out.resize(out.size() - z.avail_out);
        if (rc == Z_BUF_ERROR && z.avail_in) rc = Z_OK;  // output full: grow and go on
    }
    inflateEnd(&z);
    if (rc != Z_STREAM_END)
        return make_error(Errc::corrupt, "", std::nullopt,
                          out.size() >= kMaxInflated ? "the deflated dataset decodes to more than 4 GiB"
                                                     : "the deflated dataset is corrupt or cut short");
    return out;
}

class SpanStream final : public DcmInputStream {
public:
    SpanStream(std::span<const std::byte> bytes, Inflated keep, offile_off_t offset)
        : DcmInputStream(&producer_), producer_(bytes), keep_(std::move(keep)) {
        if (offset > 0) skip(offset);
    }
    DcmInputStreamFactory* newFactory() const override;
    // A deflated dataset is inflated here, at once and in full, instead of through
    // DCMTK's filter (which has no factory, so values would be allocated as claimed).
    OFCondition installCompressionFilter(E_StreamCompression type) override {
        if (type != ESC_zlib || keep_) return EC_UnsupportedEncoding;
        auto rest = producer_.peek_rest();
        auto out = inflate_all(rest);
        if (!out) {
            why_ = out.error().message;
            return EC_InvalidStream;
        }
        keep_ = std::make_shared<const std::vector<std::byte>>(std::move(*out));
        base_ = tell();
        producer_.rebase(*keep_);
        return EC_Normal;
    }
    const std::string& why() const { return why_; }

private:
    SpanProducer producer_;
    Inflated keep_;            // the inflated dataset the producer reads (or null)
    offile_off_t base_ = 0;    // tell() where the producer's bytes begin
    std::string why_;
};

class SpanFactory final : public DcmInputStreamFactory {
public:
    SpanFactory(std::span<const std::byte> bytes, Inflated keep, offile_off_t offset)
        : bytes_(bytes), keep_(std::move(keep)), offset_(offset) {}
    DcmInputStream* create() const override { return new SpanStream(bytes_, keep_, offset_); }
    DcmInputStreamFactory* clone() const override { return new SpanFactory(*this); }
    // As DCMTK's file stream factory: nothing in DCMTK tells the two apart further.
    DcmInputStreamFactoryType ident() const override { return DFT_DcmInputFileStreamFactory; }

private:
    std::span<const std::byte> bytes_;
    Inflated keep_;
    offile_off_t offset_;
};

DcmInputStreamFactory* SpanStream::newFactory() const {
    return new SpanFactory(producer_.bytes(), keep_, tell() - base_);
}

// DCMTK's dictionary as the build found it (plugins/dicom_dictionary), compiled in.
struct DictRow {
    Uint16 group, element, upper_group, upper_element;
    int vr;
    const char *name;
    int vm_min, vm_max;
    const char *version, *creator;
    DcmDictRangeRestriction group_range, element_range;
};
const DictRow kDictionary[] = {
#include "dicom_dictionary.inc"
};

// DCMTK builds its dictionary on first use from the files DCMDICTPATH names,
// else from its default files: 430 kB of text parsed with sscanf, most of the
// time of a small series. Unless the user named files, DCMTK is pointed at an
// empty one for that moment and the compiled-in table is added instead. (The
// variable is set and removed around that one call, at the first DICOM read.)
bool load_dictionary() {
    const char* user = std::getenv(DCM_DICT_ENVIRONMENT_VARIABLE);
    if (user && *user) return dcmDataDict.isDictionaryLoaded();
    if (::setenv(DCM_DICT_ENVIRONMENT_VARIABLE, "/dev/null", 1) != 0) return dcmDataDict.isDictionaryLoaded();
    const bool created = dcmDataDict.isDictionaryLoaded();
    ::unsetenv(DCM_DICT_ENVIRONMENT_VARIABLE);
    if (!created) return false;
    DcmDataDictionary& d = dcmDataDict.wrlock();
    for (const DictRow& r : kDictionary) {
        auto* e = new DcmDictEntry(r.group, r.element, r.upper_group, r.upper_element, DcmVR(static_cast<DcmEVR>(r.vr)),
                                   r.name, r.vm_min, r.vm_max, r.version, OFFalse, r.creator);
        e->setGroupRangeRestriction(r.group_range);
        e->setElementRangeRestriction(r.element_range);
        d.addEntry(e);
    }
    dcmDataDict.wrunlock();
    return true;
}

bool setup() {
    // The library never prints: DCMTK's own warnings would go to stderr.
    OFLog::configure(OFLogger::FATAL_LOG_LEVEL);
    if (!load_dictionary()) return false;
    // Some converters write known attributes as UN; read them as what they are.
    dcmEnableUnknownVRConversion.set(OFTrue);
    DcmRLEDecoderRegistration::registerCodecs();
    DJDecoderRegistration::registerCodecs();
    DJLSDecoderRegistration::registerCodecs();
    std::atexit(teardown);
    return true;
}
}  // namespace

Status init(const std::string& file) {
    static std::once_flag once;
    static bool dictionary = false;
    std::call_once(once, [] { dictionary = setup(); });
    if (!dictionary)
        return make_error(Errc::internal, file, std::nullopt,
                          "DCMTK found no DICOM data dictionary (check DCMDICTPATH)");
    return Status::success();
}

namespace {

// DCMTK's words for a parse that failed; where the data ended first, what that means.
std::string unreadable(const OFCondition& c) {
    std::string m = std::string("not readable as DICOM: ") + c.text();
    if (c == EC_StreamNotifyClient) m += " (an element runs past the end of the data)";
    return m;
}

// Whether the file's meta header names the deflated transfer syntax: such a
// file is inflated in memory (load_memory), never through DCMTK's filter.
bool deflated_file(const std::string& path) {
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) return false;
    unsigned char b[1024];
    const std::size_t n = std::fread(b, 1, sizeof b, f);
    std::fclose(f);
    if (n < 132 || !std::equal(b + 128, b + 132, "DICM")) return false;
    // Group 2 is explicit VR little endian: tag, VR, 16-bit length (32-bit after OB, UN ...).
    for (std::size_t at = 132; at + 8 <= n;) {
        const unsigned group = b[at] | b[at + 1] << 8, element = b[at + 2] | b[at + 3] << 8;
        if (group != 2) return false;
        const bool long_form = (b[at + 4] == 'O' || b[at + 4] == 'U' || b[at + 4] == 'S') && b[at + 5] != 'H' &&
                               b[at + 5] != 'S' && b[at + 5] != 'I' && b[at + 5] != 'L';
        std::size_t len = b[at + 6] | b[at + 7] << 8, head = 8;
        if (long_form) {
            if (at + 12 > n) return false;
            len = b[at + 8] | b[at + 9] << 8 | b[at + 10] << 16 | std::size_t{b[at + 11]} << 24;
            head = 12;
        }
        if (element == 0x10) {
            static const char kDeflate[] = "1.2.840.10008.1.2.1.99";
            const std::size_t k = sizeof kDeflate - 1;
            return len >= k && at + head + k <= n && std::equal(b + at + head, b + at + head + k, kDeflate) &&
                   (len == k || b[at + head + k] == 0 || b[at + head + k] == ' ');
        }
        at += head + len;
    }
    return false;
}

}  // namespace

DcmDataset* Loaded::dataset() const { return file ? file->getDataset() : nullptr; }

Result<Loaded> load_path(const std::string& path) {
    VOLIO_TRY(init(path));
    if (deflated_file(path)) {
        std::error_code ec;
        const auto size = std::filesystem::file_size(path, ec);
        std::vector<std::byte> bytes(ec ? 0 : static_cast<std::size_t>(size));
        std::FILE* f = std::fopen(path.c_str(), "rb");
        const bool ok = f && !ec && std::fread(bytes.data(), 1, bytes.size(), f) == bytes.size();
        if (f) std::fclose(f);
        if (!ok) return make_error(Errc::cannot_open, path, std::nullopt, "cannot read the file");
        return load_memory(bytes, path);
    }
    Loaded l;
    l.file = std::make_unique<DcmFileFormat>();
    OFCondition c = l.file->loadFile(path.c_str(), EXS_Unknown, EGL_noChange, kLazyBytes, ERM_autoDetect);
    if (c.bad()) return make_error(Errc::corrupt, path, std::nullopt, unreadable(c));
    return l;
}

Result<Loaded> load_memory(std::span<const std::byte> bytes, const std::string& name) {
    VOLIO_TRY(init(name));
    Loaded l;
    l.file = std::make_unique<DcmFileFormat>();
    SpanStream in(bytes, nullptr, 0);
    l.file->transferInit();
    OFCondition c = l.file->read(in, EXS_Unknown, EGL_noChange, kLazyBytes);
    l.file->transferEnd();
    if (c.bad() && !in.why().empty())
        return make_error(Errc::corrupt, name, std::nullopt, "not readable as DICOM: " + in.why());
    // The long values were skipped (so they are within the bytes); now copied in,
    // so that the dataset does not outlive the caller's bytes.
    if (c.good()) c = l.file->loadAllDataIntoMemory();
    if (c.bad()) return make_error(Errc::corrupt, name, std::nullopt, unreadable(c));
    return l;
}

Status parallel_for(std::size_t n, const std::function<Status(std::size_t)>& f) {
    const std::size_t workers = std::min<std::size_t>(n, std::max(1u, std::thread::hardware_concurrency()));
    std::vector<Status> result(n);
    std::atomic<std::size_t> next{0};
    std::atomic<bool> failed{false};
    auto work = [&] {
        for (std::size_t i; !failed && (i = next++) < n;) {
            result[i] = f(i);
            if (!result[i]) failed = true;
        }
    };
    if (workers <= 1) {
        work();
    } else {
        std::vector<std::thread> pool;
        for (std::size_t w = 0; w < workers; ++w) pool.emplace_back(work);
        for (auto& t : pool) t.join();
    }
    for (auto& r : result)
        if (!r) return r;
    return Status::success();
}

}  // namespace volio::dicom
