#include "tools/hmd_view/gl_renderer.hpp"

#define GL_GLEXT_PROTOTYPES 1
#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/gl.h>
#include <GL/glext.h>

#include <cmath>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

namespace tp::hmd {
namespace {

// Shading: a sky light from above and a lamp at the eye (so faces turned to the viewer read as
// surfaces), both two-sided (room meshes are seen from inside), and haze with distance.
const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 pos;
layout(location = 1) in vec3 nrm;
uniform mat4 mvp;
uniform mat4 model;
uniform mat3 normal_matrix;
out vec3 p_w;
out vec3 n_w;
void main() {
  p_w = (model * vec4(pos, 1.0)).xyz;
  n_w = normal_matrix * nrm;
  gl_Position = mvp * vec4(pos, 1.0);
}
)";

const char* kFragmentShader = R"(#version 330 core
in vec3 p_w;
in vec3 n_w;
uniform vec3 rgb;
uniform vec3 eye;
uniform vec3 sky;
out vec4 colour;
void main() {
  vec3 n = normalize(n_w);
  vec3 v = normalize(eye - p_w);
  if (dot(n, v) < 0.0) n = -n;
  float sun = max(dot(n, normalize(vec3(0.35, 0.5, 1.0))), 0.0);
  float lamp = max(dot(n, v), 0.0);
  vec3 c = rgb * (0.22 + 0.45 * sun + 0.38 * lamp);
  float haze = clamp((length(eye - p_w) - 6.0) / 40.0, 0.0, 0.6);
  colour = vec4(mix(c, sky, haze), 1.0);
}
)";

std::string EglErrorText(const std::string& what) {
  char code[16];
  std::snprintf(code, sizeof code, "0x%04x", static_cast<unsigned>(eglGetError()));
  return what + " failed (EGL error " + code + ")";
}

GLuint CompileShader(GLenum type, const char* source) {
  const GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &source, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[1024] = {};
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    throw std::runtime_error(std::string("head view: shader does not compile: ") + log);
  }
  return s;
}

Eigen::Matrix4f Perspective(const CameraModel& c) {
  const double f = 1.0 / std::tan(0.5 * c.fov_h_deg * M_PI / 180.0);
  const double n = c.near_m, fa = c.far_m;
  Eigen::Matrix4d P = Eigen::Matrix4d::Zero();
  P(0, 0) = f;
  P(1, 1) = f * c.width / c.height;
  P(2, 2) = (fa + n) / (n - fa);
  P(2, 3) = 2.0 * fa * n / (n - fa);
  P(3, 2) = -1.0;
  return P.cast<float>();
}

}  // namespace

double CameraModel::fx() const { return 0.5 * width / std::tan(0.5 * fov_h_deg * M_PI / 180.0); }

Eigen::Vector2d CameraModel::Project(const Eigen::Vector3d& p_C) const {
  if (!(p_C.z() > 0)) return Eigen::Vector2d(NAN, NAN);
  const double f = fx();
  return Eigen::Vector2d(f * p_C.x() / p_C.z() + 0.5 * width, f * p_C.y() / p_C.z() + 0.5 * height);
}

struct GlRenderer::Impl {
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
  GLuint framebuffer = 0, colour = 0, depth = 0, program = 0;
  GLint u_mvp = -1, u_model = -1, u_normal = -1, u_rgb = -1, u_eye = -1, u_sky = -1;
  struct GpuMesh {
    GLuint vao = 0, vbo = 0;
    GLsizei vertices = 0;
  };
  std::vector<GpuMesh> meshes;

  // A surfaceless EGL display and an OpenGL 3.3 core context on it, made current.
  void CreateContext();
  // The off-screen framebuffer: an RGBA8 colour and a 24-bit depth renderbuffer of width x height.
  void CreateFramebuffer(int width, int height);
  // The shader program, linked, and its uniforms' locations.
  void CreateProgram();
};

void GlRenderer::Impl::CreateContext() {
  Impl& m = *this;
  const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (!client || std::string(client).find("EGL_MESA_platform_surfaceless") == std::string::npos)
    throw std::runtime_error(
        "head view: EGL has no surfaceless platform (EGL_MESA_platform_surfaceless); install Mesa's "
        "EGL and drivers (Debian: libegl-mesa0 libgl1-mesa-dri)");
  auto get_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (!get_display) throw std::runtime_error("head view: no eglGetPlatformDisplayEXT in libEGL");
  m.display = get_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  EGLint major = 0, minor = 0;
  if (m.display == EGL_NO_DISPLAY || !eglInitialize(m.display, &major, &minor))
    throw std::runtime_error("head view: " + EglErrorText("eglInitialize (surfaceless)") +
                             "; install libegl-mesa0 libgl1-mesa-dri");
  if (!eglBindAPI(EGL_OPENGL_API)) throw std::runtime_error("head view: " + EglErrorText("eglBindAPI"));
  const EGLint context_attributes[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 3,
                                       EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                       EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
  // No config: the context draws only into its own framebuffer object (EGL_KHR_no_config_context).
  m.context = eglCreateContext(m.display, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, context_attributes);
  if (m.context == EGL_NO_CONTEXT)
    throw std::runtime_error("head view: " + EglErrorText("eglCreateContext (OpenGL 3.3 core)"));
  if (!eglMakeCurrent(m.display, EGL_NO_SURFACE, EGL_NO_SURFACE, m.context))
    throw std::runtime_error("head view: " + EglErrorText("eglMakeCurrent"));
}

void GlRenderer::Impl::CreateFramebuffer(int width, int height) {
  Impl& m = *this;
  glGenFramebuffers(1, &m.framebuffer);
  glBindFramebuffer(GL_FRAMEBUFFER, m.framebuffer);
  glGenRenderbuffers(1, &m.colour);
  glBindRenderbuffer(GL_RENDERBUFFER, m.colour);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, m.colour);
  glGenRenderbuffers(1, &m.depth);
  glBindRenderbuffer(GL_RENDERBUFFER, m.depth);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, width, height);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, m.depth);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw std::runtime_error("head view: the off-screen framebuffer is incomplete");
}

void GlRenderer::Impl::CreateProgram() {
  Impl& m = *this;
  const GLuint vs = CompileShader(GL_VERTEX_SHADER, kVertexShader);
  const GLuint fs = CompileShader(GL_FRAGMENT_SHADER, kFragmentShader);
  m.program = glCreateProgram();
  glAttachShader(m.program, vs);
  glAttachShader(m.program, fs);
  glLinkProgram(m.program);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = 0;
  glGetProgramiv(m.program, GL_LINK_STATUS, &ok);
  if (!ok) throw std::runtime_error("head view: the shader program does not link");
  m.u_mvp = glGetUniformLocation(m.program, "mvp");
  m.u_model = glGetUniformLocation(m.program, "model");
  m.u_normal = glGetUniformLocation(m.program, "normal_matrix");
  m.u_rgb = glGetUniformLocation(m.program, "rgb");
  m.u_eye = glGetUniformLocation(m.program, "eye");
  m.u_sky = glGetUniformLocation(m.program, "sky");
}

GlRenderer::GlRenderer(const CameraModel& camera) : impl_(std::make_unique<Impl>()), camera_(camera) {
  if (camera.width < 16 || camera.height < 16 || camera.width > 8192 || camera.height > 8192)
    throw std::invalid_argument("head view: image size " + std::to_string(camera.width) + "x" +
                                std::to_string(camera.height) + " is outside 16..8192 pixels");
  Impl& m = *impl_;
  m.CreateContext();
  description_ = std::string("OpenGL ") + reinterpret_cast<const char*>(glGetString(GL_VERSION)) +
                 " / " + reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  m.CreateFramebuffer(camera.width, camera.height);
  m.CreateProgram();
  glEnable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  glViewport(0, 0, camera.width, camera.height);
  image_.create(camera.height, camera.width, CV_8UC3);
  rgba_.create(camera.height, camera.width, CV_8UC4);
}

GlRenderer::~GlRenderer() {
  Impl& m = *impl_;
  if (m.context != EGL_NO_CONTEXT) {
    for (auto& g : m.meshes) {
      glDeleteBuffers(1, &g.vbo);
      glDeleteVertexArrays(1, &g.vao);
    }
    if (m.program) glDeleteProgram(m.program);
    glDeleteRenderbuffers(1, &m.colour);
    glDeleteRenderbuffers(1, &m.depth);
    glDeleteFramebuffers(1, &m.framebuffer);
    eglMakeCurrent(m.display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(m.display, m.context);
  }
  if (m.display != EGL_NO_DISPLAY) eglTerminate(m.display);
}

int GlRenderer::AddMesh(const TriangleSoup& triangles) {
  if (triangles.empty() || triangles.size() % 3 != 0)
    throw std::invalid_argument("head view: a mesh needs whole triangles (got " +
                                std::to_string(triangles.size()) + " vertices)");
  // Interleaved position and face normal per vertex (flat shading).
  std::vector<float> data;
  data.reserve(triangles.size() * 6);
  for (size_t i = 0; i < triangles.size(); i += 3) {
    const Eigen::Vector3f& a = triangles[i];
    const Eigen::Vector3f& b = triangles[i + 1];
    const Eigen::Vector3f& c = triangles[i + 2];
    Eigen::Vector3f n = (b - a).cross(c - a);
    n = n.norm() > 0 ? n.normalized() : Eigen::Vector3f::UnitZ();
    for (const Eigen::Vector3f* v : {&a, &b, &c}) data.insert(data.end(), {v->x(), v->y(), v->z(), n.x(), n.y(), n.z()});
  }
  Impl::GpuMesh g;
  glGenVertexArrays(1, &g.vao);
  glBindVertexArray(g.vao);
  glGenBuffers(1, &g.vbo);
  glBindBuffer(GL_ARRAY_BUFFER, g.vbo);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(data.size() * sizeof(float)), data.data(), GL_STATIC_DRAW);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), nullptr);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float),
                        reinterpret_cast<const void*>(3 * sizeof(float)));
  glEnableVertexAttribArray(1);
  glBindVertexArray(0);
  g.vertices = static_cast<GLsizei>(triangles.size());
  impl_->meshes.push_back(g);
  return static_cast<int>(impl_->meshes.size()) - 1;
}

const cv::Mat& GlRenderer::Render(const Eigen::Isometry3d& X_WC, const std::vector<DrawItem>& items,
                                  const Eigen::Vector3f& sky_rgb) {
  Impl& m = *impl_;
  // GL's eye frame looks along -z with y up: C's y and z flipped.
  Eigen::Matrix4d gl_from_C = Eigen::Matrix4d::Identity();
  gl_from_C(1, 1) = -1;
  gl_from_C(2, 2) = -1;
  const Eigen::Matrix4d view = gl_from_C * X_WC.inverse(Eigen::Isometry).matrix();
  const Eigen::Matrix4d projection_view = Perspective(camera_).cast<double>() * view;
  const Eigen::Vector3f eye = X_WC.translation().cast<float>();

  glBindFramebuffer(GL_FRAMEBUFFER, m.framebuffer);
  glClearColor(sky_rgb.x(), sky_rgb.y(), sky_rgb.z(), 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glUseProgram(m.program);
  glUniform3fv(m.u_eye, 1, eye.data());
  glUniform3fv(m.u_sky, 1, sky_rgb.data());
  for (const DrawItem& item : items) {
    if (item.mesh < 0 || item.mesh >= static_cast<int>(m.meshes.size())) continue;
    const Eigen::Matrix4f mvp = (projection_view * item.X_WM).cast<float>();
    const Eigen::Matrix4f model = item.X_WM.cast<float>();
    const Eigen::Matrix3f normal = item.X_WM.topLeftCorner<3, 3>().inverse().transpose().cast<float>();
    glUniformMatrix4fv(m.u_mvp, 1, GL_FALSE, mvp.data());  // Eigen is column-major, as GL
    glUniformMatrix4fv(m.u_model, 1, GL_FALSE, model.data());
    glUniformMatrix3fv(m.u_normal, 1, GL_FALSE, normal.data());
    glUniform3fv(m.u_rgb, 1, item.rgb.data());
    const Impl::GpuMesh& g = m.meshes[item.mesh];
    glBindVertexArray(g.vao);
    glDrawArrays(GL_TRIANGLES, 0, g.vertices);
  }
  glBindVertexArray(0);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, camera_.width, camera_.height, GL_BGRA, GL_UNSIGNED_BYTE, rgba_.data);
  cv::cvtColor(rgba_, image_, cv::COLOR_BGRA2BGR);
  cv::flip(image_, image_, 0);  // GL's first row is the bottom one
  return image_;
}

TriangleSoup UnitCube() {
  TriangleSoup t;
  // Each face as two triangles, counter-clockwise seen from outside.
  for (int axis = 0; axis < 3; ++axis) {
    for (int sign : {-1, 1}) {
      Eigen::Vector3f n = Eigen::Vector3f::Zero();
      n[axis] = static_cast<float>(sign);
      Eigen::Vector3f u = Eigen::Vector3f::Zero(), v = Eigen::Vector3f::Zero();
      u[(axis + 1) % 3] = 0.5f;
      v[(axis + 2) % 3] = 0.5f;
      if (sign < 0) std::swap(u, v);
      const Eigen::Vector3f c = 0.5f * n;
      const Eigen::Vector3f p[4] = {c - u - v, c + u - v, c + u + v, c - u + v};
      t.insert(t.end(), {p[0], p[1], p[2], p[0], p[2], p[3]});
    }
  }
  return t;
}

TriangleSoup UnitSphere(int slices, int stacks) {
  TriangleSoup t;
  auto at = [&](int i, int j) {
    const double theta = M_PI * j / stacks, phi = 2 * M_PI * i / slices;
    return Eigen::Vector3f(static_cast<float>(std::sin(theta) * std::cos(phi)),
                           static_cast<float>(std::sin(theta) * std::sin(phi)),
                           static_cast<float>(std::cos(theta)));
  };
  for (int j = 0; j < stacks; ++j) {
    for (int i = 0; i < slices; ++i) {
      const Eigen::Vector3f a = at(i, j), b = at(i, j + 1), c = at(i + 1, j + 1), d = at(i + 1, j);
      if (j > 0) t.insert(t.end(), {a, b, d});
      if (j < stacks - 1) t.insert(t.end(), {d, b, c});
    }
  }
  return t;
}

}  // namespace tp::hmd
