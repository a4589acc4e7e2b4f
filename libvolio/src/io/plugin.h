// Optional modules volio loads only when a file needs them. OpenImageIO (image
// stacks, the renderer's PNG/TIFF/EXR images) lives in libvolio-oiio.so
// (plugins/oiio/oiio_plugin.h): linked in, its ~260 shared libraries made
// every run start in most of a second.
#pragma once

#include <string>

namespace volio::plugin {

// The function `symbol` of the OpenImageIO plugin, loading it on first use;
// nullptr with the reason in `why` when the plugin or the function is missing.
// Looked for in $VOLIO_PLUGIN_DIR, then beside the running program's folder as
// installed (BINDIR/../LIBDIR/volio) or in the build tree (BUILD/LIBDIR/volio),
// then in the configured install folder.
void* oiio_symbol(const char* symbol, std::string& why);

}  // namespace volio::plugin
