#pragma once
// OpenGL through libOSMesa opened on first use (dlopen), not linked: OSMesa brings LLVM
// (llvmpipe), whose load-time relocations cost every animkit process that never renders about
// 45 ms at start (measured: `animkit --version` 79 ms linked, the batch runner's items pay it
// each time). The renderer calls gl::glClear(...) etc.: pointers resolved once by load().
#define GL_GLEXT_PROTOTYPES
#include <GL/osmesa.h>
#include <GL/gl.h>
#include <GL/glext.h>

#define ANIMKIT_GL_FUNCTIONS(X) \
  X(OSMesaCreateContextExt) \
  X(OSMesaDestroyContext) \
  X(OSMesaMakeCurrent) \
  X(glActiveTexture) \
  X(glAttachShader) \
  X(glBindBuffer) \
  X(glBindFramebuffer) \
  X(glBindRenderbuffer) \
  X(glBindTexture) \
  X(glBindVertexArray) \
  X(glBlendFunc) \
  X(glBlitFramebuffer) \
  X(glBufferData) \
  X(glCheckFramebufferStatus) \
  X(glClear) \
  X(glClearColor) \
  X(glClearDepth) \
  X(glCompileShader) \
  X(glCreateProgram) \
  X(glCreateShader) \
  X(glCullFace) \
  X(glDeleteBuffers) \
  X(glDeleteFramebuffers) \
  X(glDeleteRenderbuffers) \
  X(glDeleteShader) \
  X(glDeleteTextures) \
  X(glDeleteVertexArrays) \
  X(glDepthFunc) \
  X(glDepthMask) \
  X(glDisable) \
  X(glDisableVertexAttribArray) \
  X(glDrawArrays) \
  X(glDrawElements) \
  X(glEnable) \
  X(glEnableVertexAttribArray) \
  X(glFramebufferRenderbuffer) \
  X(glGenBuffers) \
  X(glGenerateMipmap) \
  X(glGenFramebuffers) \
  X(glGenRenderbuffers) \
  X(glGenTextures) \
  X(glGenVertexArrays) \
  X(glGetError) \
  X(glGetIntegerv) \
  X(glGetProgramInfoLog) \
  X(glGetProgramiv) \
  X(glGetShaderInfoLog) \
  X(glGetShaderiv) \
  X(glGetString) \
  X(glGetUniformLocation) \
  X(glLineWidth) \
  X(glLinkProgram) \
  X(glPixelStorei) \
  X(glPolygonMode) \
  X(glPolygonOffset) \
  X(glReadPixels) \
  X(glRenderbufferStorage) \
  X(glRenderbufferStorageMultisample) \
  X(glShaderSource) \
  X(glTexImage2D) \
  X(glTexParameteri) \
  X(glUniform1f) \
  X(glUniform1i) \
  X(glUniform3f) \
  X(glUniform3fv) \
  X(glUniform4f) \
  X(glUniformMatrix3fv) \
  X(glUniformMatrix4fv) \
  X(glUseProgram) \
  X(glVertexAttrib2f) \
  X(glVertexAttrib3f) \
  X(glVertexAttrib4f) \
  X(glVertexAttribPointer) \
  X(glViewport)

namespace animkit::render::gl {
#define ANIMKIT_GL_DECLARE(name) extern decltype(&::name) name;
ANIMKIT_GL_FUNCTIONS(ANIMKIT_GL_DECLARE)
#undef ANIMKIT_GL_DECLARE
/// Opens libOSMesa and resolves every function (once, thread-safe). Throws EnvironmentError
/// naming the library or the missing function.
void load();
}  // namespace animkit::render::gl
