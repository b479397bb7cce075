#pragma once

#include <squall/platforms/gl_context.h>

#include <string>

namespace squall::platforms::gl {

// One per platform: the rows of the list in gl_context.cpp.
std::unique_ptr<Context> createOSMesaContext(const ContextDesc& desc);
std::unique_ptr<Context> createEGLContext(const ContextDesc& desc);

// dlopen of the first library of the list that loads; throws Error naming them all.
void* openLibrary(const char* const* names, const char* what);

}  // namespace squall::platforms::gl
