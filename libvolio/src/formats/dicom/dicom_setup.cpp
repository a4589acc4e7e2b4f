// DCMTK set-up: the decoders are registered once per process and the data
// dictionary is checked (a wrong DCMDICTPATH gives an empty one silently).
#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <mutex>
#include <thread>
#include <vector>

#include "dcmtk/config/osconfig.h"  // first, as DCMTK wants
#include "dcmtk/dcmdata/dcdict.h"
#include "dcmtk/dcmdata/dcfilefo.h"
#include "dcmtk/dcmdata/dcistrmb.h"
#include "dcmtk/dcmdata/dcrledrg.h"
#include "dcmtk/dcmdata/dcvr.h"
#include "dcmtk/dcmjpeg/djdecode.h"
#include "dcmtk/dcmjpls/djdecode.h"
#include "dcmtk/oflog/oflog.h"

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

bool setup() {
    // The library never prints: DCMTK's own warnings would go to stderr.
    OFLog::configure(OFLogger::FATAL_LOG_LEVEL);
    // Some converters write known attributes as UN; read them as what they are.
    dcmEnableUnknownVRConversion.set(OFTrue);
    DcmRLEDecoderRegistration::registerCodecs();
    DJDecoderRegistration::registerCodecs();
    DJLSDecoderRegistration::registerCodecs();
    std::atexit(teardown);
    return dcmDataDict.isDictionaryLoaded();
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

DcmDataset* Loaded::dataset() const { return file ? file->getDataset() : nullptr; }

Result<Loaded> load_path(const std::string& path) {
    VOLIO_TRY(init(path));
    Loaded l;
    l.file = std::make_unique<DcmFileFormat>();
    OFCondition c = l.file->loadFile(path.c_str(), EXS_Unknown, EGL_noChange, kLazyBytes, ERM_autoDetect);
    if (c.bad()) return make_error(Errc::corrupt, path, std::nullopt, std::string("not readable as DICOM: ") + c.text());
    return l;
}

Result<Loaded> load_memory(std::span<const std::byte> bytes, const std::string& name) {
    VOLIO_TRY(init(name));
    Loaded l;
    l.file = std::make_unique<DcmFileFormat>();
    DcmInputBufferStream in;
    in.setBuffer(bytes.data(), static_cast<offile_off_t>(bytes.size()));
    in.setEos();
    l.file->transferInit();
    OFCondition c = l.file->read(in, EXS_Unknown, EGL_noChange, DCM_MaxReadLength);
    l.file->transferEnd();
    if (c.bad()) return make_error(Errc::corrupt, name, std::nullopt, std::string("not readable as DICOM: ") + c.text());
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
