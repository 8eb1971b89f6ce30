#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <utility>

#include "sim/render/gl_program_internal.h"

namespace meshgrasp::sim {
namespace {

const char* GlErrorName(GLenum error) {
  switch (error) {
    case GL_INVALID_ENUM:
      return "GL_INVALID_ENUM";
    case GL_INVALID_VALUE:
      return "GL_INVALID_VALUE";
    case GL_INVALID_OPERATION:
      return "GL_INVALID_OPERATION";
    case GL_INVALID_FRAMEBUFFER_OPERATION:
      return "GL_INVALID_FRAMEBUFFER_OPERATION";
    case GL_OUT_OF_MEMORY:
      return "GL_OUT_OF_MEMORY";
    default:
      return "unknown GL error";
  }
}

GLuint CompileShader(GLenum type, const char* source, const char* name) {
  const GLuint shader = glCreateShader(type);
  glShaderSource(shader, 1, &source, nullptr);
  glCompileShader(shader);
  GLint ok = GL_FALSE;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (ok != GL_TRUE) {
    GLint length = 0;
    glGetShaderiv(shader, GL_INFO_LOG_LENGTH, &length);
    std::string log(static_cast<size_t>(std::max(length, 1)), '\0');
    glGetShaderInfoLog(shader, length, nullptr, log.data());
    glDeleteShader(shader);
    throw std::runtime_error(std::string("RgbdRenderer: ") + name + " shader does not compile:\n" +
                             log.c_str());
  }
  return shader;
}

}  // namespace

void CheckGl(const char* what) {
  std::string errors;
  for (GLenum error = glGetError(); error != GL_NO_ERROR; error = glGetError()) {
    errors += (errors.empty() ? "" : ", ") + std::string(GlErrorName(error));
  }
  if (!errors.empty())
    throw std::runtime_error(std::string("RgbdRenderer: ") + what + ": " + errors);
}

GLuint LinkProgram(const char* vertex_source, const char* fragment_source) {
  const GLuint vertex = CompileShader(GL_VERTEX_SHADER, vertex_source, "vertex");
  GLuint fragment = 0;
  try {
    fragment = CompileShader(GL_FRAGMENT_SHADER, fragment_source, "fragment");
  } catch (...) {
    glDeleteShader(vertex);
    throw;
  }
  const GLuint program = glCreateProgram();
  glAttachShader(program, vertex);
  glAttachShader(program, fragment);
  glLinkProgram(program);
  glDeleteShader(vertex);  // flagged; freed with the program
  glDeleteShader(fragment);
  GLint ok = GL_FALSE;
  glGetProgramiv(program, GL_LINK_STATUS, &ok);
  if (ok != GL_TRUE) {
    GLint length = 0;
    glGetProgramiv(program, GL_INFO_LOG_LENGTH, &length);
    std::string log(static_cast<size_t>(std::max(length, 1)), '\0');
    glGetProgramInfoLog(program, length, nullptr, log.data());
    glDeleteProgram(program);
    throw std::runtime_error(std::string("RgbdRenderer: shader program does not link:\n") +
                             log.c_str());
  }
  return program;
}

GLint UniformLocation(GLuint program, const char* name) {
  const GLint found = glGetUniformLocation(program, name);
  if (found < 0) {
    throw std::runtime_error(std::string("RgbdRenderer: shader has no uniform ") + name);
  }
  return found;
}

RenderTargets::RenderTargets(std::vector<GLenum> color_formats)
    : formats_(std::move(color_formats)), color_renderbuffers_(formats_.size(), 0) {}

void RenderTargets::Ensure(int width, int height) {
  if (fbo_ != 0 && width == width_ && height == height_) return;
  Delete();
  const GLsizei count = static_cast<GLsizei>(formats_.size());
  glGenFramebuffers(1, &fbo_);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  glGenRenderbuffers(count, color_renderbuffers_.data());
  std::vector<GLenum> draw_buffers(formats_.size());
  for (GLsizei i = 0; i < count; ++i) {
    glBindRenderbuffer(GL_RENDERBUFFER, color_renderbuffers_[i]);
    glRenderbufferStorage(GL_RENDERBUFFER, formats_[i], width, height);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0 + i, GL_RENDERBUFFER,
                              color_renderbuffers_[i]);
    draw_buffers[i] = GL_COLOR_ATTACHMENT0 + i;
  }
  glGenRenderbuffers(1, &depth_renderbuffer_);
  glBindRenderbuffer(GL_RENDERBUFFER, depth_renderbuffer_);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, width, height);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER,
                            depth_renderbuffer_);
  glDrawBuffers(count, draw_buffers.data());  // per-FBO state: set once here
  glBindRenderbuffer(GL_RENDERBUFFER, 0);
  width_ = width;
  height_ = height;
  const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
  if (status != GL_FRAMEBUFFER_COMPLETE) {
    char code[16];
    std::snprintf(code, sizeof(code), "0x%04X", status);
    Delete();
    throw std::runtime_error("RgbdRenderer: framebuffer " + std::to_string(width) + "x" +
                             std::to_string(height) + " is incomplete (status " + code + ")");
  }
  CheckGl("creating the framebuffer");
}

void RenderTargets::Read(GLuint target, int width, int height, GLenum format, GLenum type,
                         void* data) {
  glReadBuffer(GL_COLOR_ATTACHMENT0 + target);
  glReadPixels(0, 0, width, height, format, type, data);
}

void RenderTargets::Delete() {
  if (fbo_ == 0) return;
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glDeleteFramebuffers(1, &fbo_);
  glDeleteRenderbuffers(static_cast<GLsizei>(color_renderbuffers_.size()),
                        color_renderbuffers_.data());
  glDeleteRenderbuffers(1, &depth_renderbuffer_);
  fbo_ = 0;
  width_ = 0;
  height_ = 0;
}

}  // namespace meshgrasp::sim
