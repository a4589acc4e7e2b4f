// What a format plugin exports (io/plugin.h): its build id and one factory per
// reader or writer, with C names so that dlsym finds them. The objects cross
// the boundary as C++ objects: the program deletes them through their virtual
// destructors.
#pragma once

#include "volio/format.h"

#define VOLIO_PLUGIN_EXPORT extern "C" __attribute__((visibility("default")))

// Identifies the build: a program refuses a plugin whose id differs from its
// own (same version, compiler and Reader/Writer layout). Set by CMake.
#ifndef VOLIO_PLUGIN_BUILD_ID
#define VOLIO_PLUGIN_BUILD_ID "volio-dev"
#endif

// Defines volio_plugin_build_id(), the id every format plugin exports.
#define VOLIO_PLUGIN_DEFINE_BUILD_ID() \
    VOLIO_PLUGIN_EXPORT const char* volio_plugin_build_id() { return VOLIO_PLUGIN_BUILD_ID; }
