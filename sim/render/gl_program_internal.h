#pragma once
// Internal to sim/render's .cpp files: the OpenGL helpers the renderer is built from, each
// failure a std::runtime_error that says what failed: error checks, shader programs, and a
// framebuffer of several render targets. All need the caller's context current.

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>

#include <vector>

namespace meshgrasp::sim {

/// Throws naming `what` when GL recorded errors since the last check (all of them, in order).
void CheckGl(const char* what);

/// Compiles and links a program from GLSL sources; throws with the compiler's or the linker's
/// log. The caller owns the program (glDeleteProgram).
GLuint LinkProgram(const char* vertex_source, const char* fragment_source);

/// The location of uniform `name` in `program`; throws when it has none (a misspelt name, or
/// a uniform the compiler optimised away).
GLint UniformLocation(GLuint program, const char* name);

/// A framebuffer whose colour attachment i is a renderbuffer of color_formats[i] (all of them
/// drawn to, fragment output location i), with a 24-bit depth buffer. Made at the first size
/// asked for and kept while the size stays the same.
class RenderTargets {
 public:
  explicit RenderTargets(std::vector<GLenum> color_formats);
  RenderTargets(const RenderTargets&) = delete;
  RenderTargets& operator=(const RenderTargets&) = delete;

  /// Makes the framebuffer `width` x `height` unless it is already; throws when GL finds it
  /// incomplete.
  void Ensure(int width, int height);
  GLuint framebuffer() const { return fbo_; }

  /// Reads colour attachment `target` of the bound framebuffer into `data`, rows bottom-up.
  static void Read(GLuint target, int width, int height, GLenum format, GLenum type, void* data);

  /// Frees the GL objects (not done on destruction: the context may be gone by then).
  void Delete();

 private:
  std::vector<GLenum> formats_;
  GLuint fbo_ = 0;
  std::vector<GLuint> color_renderbuffers_;
  GLuint depth_renderbuffer_ = 0;
  int width_ = 0;
  int height_ = 0;
};

}  // namespace meshgrasp::sim
