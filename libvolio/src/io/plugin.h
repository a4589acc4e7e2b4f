// Optional modules volio loads only when a file needs them, so that a program
// pays for a heavy dependency only when it uses it:
//   libvolio-oiio.so   OpenImageIO: image stacks, the renderer's PNG/TIFF/EXR
//                      (plugins/oiio/oiio_plugin.h, a C interface); linked in,
//                      its ~260 shared libraries made every run start in most
//                      of a second.
//   libvolio-dicom.so  the DICOM reader (DCMTK, OpenJPEG, libxml2, ICU) and
//   libvolio-tiff.so   the TIFF reader and writer (libtiff and its codecs):
//                      linked in, these two made every start take 18.3 ms of
//                      CPU instead of 3.6 (bench/RESULTS.md).
// The format plugins are built from libvolio/src/formats/{dicom,tiff} with a
// private copy of the library code they use (nothing of it is exported), and
// export one factory per reader or writer (plugin_entry.h). They are C++
// interfaces: a plugin must come from the same build as the program, which
// the build id checks.
#pragma once

#include <memory>
#include <string>

#include "volio/format.h"

namespace volio::plugin {

// The function `symbol` of plugin `name` ("oiio", "dicom", "tiff": the file
// libvolio-NAME.so), loading it on first use; nullptr with the reason in `why`
// when the plugin or the function is missing. Looked for in $VOLIO_PLUGIN_DIR,
// then beside the running program's folder as installed (BINDIR/../LIBDIR/volio)
// or in the build tree (BUILD/LIBDIR/volio), then in the configured install folder.
void* symbol(const char* name, const char* symbol, std::string& why);

// OpenImageIO's C interface (plugins/oiio/oiio_plugin.h).
inline void* oiio_symbol(const char* fn, std::string& why) { return symbol("oiio", fn, why); }

// The reader / writer of format plugin `name` (its volio_NAME_make_reader /
// _make_writer). When the plugin cannot be used, a stand-in whose every call
// fails with the reason (Errc::unsupported), so callers need no special case.
std::unique_ptr<Reader> make_reader(const char* name);
std::unique_ptr<Writer> make_writer(const char* name);

}  // namespace volio::plugin
