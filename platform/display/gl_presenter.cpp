#include "gl_presenter.h"

#include <GLES3/gl3.h>

#include <algorithm>
#include <stdexcept>
#include <string>

namespace fdvr {

namespace {

const char* kVertex = R"(#version 300 es
out vec2 uv;
void main() {
  // One triangle covering the viewport; uv (0,0) is the image's top-left pixel.
  vec2 p = vec2(float((gl_VertexID & 1) << 2) - 1.0, float((gl_VertexID & 2) << 1) - 1.0);
  uv = vec2(0.5 * (p.x + 1.0), 1.0 - 0.5 * (p.y + 1.0));
  gl_Position = vec4(p, 0.0, 1.0);
})";

const char* kFragment = R"(#version 300 es
precision mediump float;
in vec2 uv;
uniform sampler2D image;
out vec4 color;
void main() { color = vec4(texture(image, uv).rgb, 1.0); })";

unsigned compile(GLenum type, const char* src) {
  GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[1024];
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    throw std::runtime_error(std::string("presenter shader: ") + log);
  }
  return s;
}

unsigned char to_byte(float v) {
  if (!(v > 0.f)) return 0;
  if (v >= 1.f) return 255;
  return (unsigned char)(v * 255.f + 0.5f);
}

}  // namespace

GlPresenter::GlPresenter() {
  GLuint vs = compile(GL_VERTEX_SHADER, kVertex), fs = compile(GL_FRAGMENT_SHADER, kFragment);
  program_ = glCreateProgram();
  glAttachShader(program_, vs);
  glAttachShader(program_, fs);
  glLinkProgram(program_);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = 0;
  glGetProgramiv(program_, GL_LINK_STATUS, &ok);
  if (!ok) throw std::runtime_error("presenter shader program did not link");
  glGenVertexArrays(1, &vao_);
  glGenTextures(1, &texture_);
  glBindTexture(GL_TEXTURE_2D, texture_);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
}

GlPresenter::~GlPresenter() {
  glDeleteTextures(1, &texture_);
  glDeleteVertexArrays(1, &vao_);
  glDeleteProgram(program_);
}

void GlPresenter::ensure_size(int w, int h) {
  if (w == w_ && h == h_) return;
  w_ = w;
  h_ = h;
  glBindTexture(GL_TEXTURE_2D, texture_);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, w, h, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
}

void GlPresenter::upload(const Image& image) {
  ensure_size(image.width, image.height);
  staging_.resize(image.pixels.size() * 4);
  for (size_t i = 0; i < image.pixels.size(); ++i) {
    const Vec4& c = image.pixels[i];
    staging_[i * 4] = to_byte(c.x);
    staging_[i * 4 + 1] = to_byte(c.y);
    staging_[i * 4 + 2] = to_byte(c.z);
    staging_[i * 4 + 3] = 255;
  }
  upload_rgba8(staging_.data(), image.width, image.height);
}

void GlPresenter::upload_rgba8(const std::uint8_t* rgba, int w, int h) {
  ensure_size(w, h);
  glBindTexture(GL_TEXTURE_2D, texture_);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, rgba);
}

void GlPresenter::draw(unsigned framebuffer, int fb_w, int fb_h) { draw(framebuffer, fb_w, fb_h, 0, 0, fb_w, fb_h); }

void GlPresenter::draw(unsigned framebuffer, int fb_w, int fb_h, int rx, int ry, int rw, int rh) {
  glBindFramebuffer(GL_FRAMEBUFFER, framebuffer);
  glViewport(0, 0, fb_w, fb_h);
  glDisable(GL_BLEND);
  glDisable(GL_SCISSOR_TEST);
  glClearColor(0.f, 0.f, 0.f, 1.f);
  glClear(GL_COLOR_BUFFER_BIT);
  if (w_ <= 0 || h_ <= 0) return;
  // Fit the image's aspect into the framebuffer, centred.
  const double s = std::min(double(rw) / w_, double(rh) / h_);
  const int vw = int(w_ * s + 0.5), vh = int(h_ * s + 0.5);
  glViewport(rx + (rw - vw) / 2, fb_h - ry - rh + (rh - vh) / 2, vw, vh);  // GL's origin is bottom left
  glUseProgram(program_);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, texture_);
  glUniform1i(glGetUniformLocation(program_, "image"), 0);
  glBindVertexArray(vao_);
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glBindVertexArray(0);
  glViewport(0, 0, fb_w, fb_h);
}

}  // namespace fdvr
