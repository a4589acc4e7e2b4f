// libvolio-dicom.so's entry points (io/plugin.h, io/plugin_entry.h).
#include "formats/dicom/dicom.h"
#include "io/plugin_entry.h"

VOLIO_PLUGIN_DEFINE_BUILD_ID()

VOLIO_PLUGIN_EXPORT volio::Reader* volio_dicom_make_reader() { return volio::dicom::make_reader().release(); }
