// libvolio-tiff.so's entry points (io/plugin.h, io/plugin_entry.h).
#include "formats/tiff/tiff.h"
#include "io/plugin_entry.h"

VOLIO_PLUGIN_DEFINE_BUILD_ID()

VOLIO_PLUGIN_EXPORT volio::Reader* volio_tiff_make_reader() { return volio::tiff::make_reader().release(); }
VOLIO_PLUGIN_EXPORT volio::Writer* volio_tiff_make_writer() { return volio::tiff::make_writer().release(); }
