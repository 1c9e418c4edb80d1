#include "stablebc/envs/mujoco_render.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <fmt/format.h>
#include <mujoco/mujoco.h>

#include <cstring>
#include <mutex>
#include <opencv2/imgproc.hpp>

#include "stablebc/common/error.h"
#include "stablebc/envs/mujoco_text.h"

namespace stablebc::envs {
namespace {

// A failure of EGL, with its error code and what headless rendering needs.
[[noreturn]] void fail(const std::string& what) {
  throw Error(fmt::format("MuJoCo's renderer: {} (EGL error 0x{:x}; headless rendering needs Mesa's EGL and its "
                          "software driver: libegl-mesa0 and libgl1-mesa-dri, from scripts/setup.sh)",
                          what, eglGetError()));
}

// Mesa's surfaceless platform: an EGL display with no window system and no
// GPU. Initialised once per process and never terminated (terminating it would
// end every renderer's context).
EGLDisplay surfaceless_display() {
  static EGLDisplay display = EGL_NO_DISPLAY;
  static std::once_flag once;
  std::call_once(once, [] {
    const auto get_display =
        reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
    if (!get_display) return;
    EGLDisplay d = get_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    EGLint major = 0, minor = 0;
    if (d != EGL_NO_DISPLAY && eglInitialize(d, &major, &minor)) display = d;
  });
  return display;
}

}  // namespace

struct MujocoRenderer::Impl {
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
  mjModel* model = nullptr;  // the renderer's own copy, its offscreen buffer sized
  mjvScene scene{};
  mjvOption option{};
  mjrContext render{};
  int width = 0, height = 0;
  bool scene_made = false, render_made = false;

  void make_current() const {
    if (!eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context)) fail("cannot make its OpenGL context current");
  }
  ~Impl() {
    if (context != EGL_NO_CONTEXT) eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context);
    if (render_made) mjr_freeContext(&render);
    if (scene_made) mjv_freeScene(&scene);
    if (model) mj_deleteModel(model);
    if (context != EGL_NO_CONTEXT) {
      eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      eglDestroyContext(display, context);
    }
  }
};

MujocoRenderer::MujocoRenderer(const mjModel_* model, int width, int height) : impl_(std::make_unique<Impl>()) {
  if (!model) throw InternalError("MujocoRenderer: no model");
  if (width < 16 || height < 16 || width > 4096 || height > 4096)
    throw InputError(fmt::format("MuJoCo's renderer: frame size {} x {} px is outside 16-4096", width, height));
  route_mujoco_errors();  // a failing render context throws rather than waiting for Enter
  auto& m = *impl_;
  m.width = width;
  m.height = height;
  m.display = surfaceless_display();
  if (m.display == EGL_NO_DISPLAY) fail("no EGL display on Mesa's surfaceless platform");
  // (A pbuffer-capable configuration: the surfaceless platform has no windows; MuJoCo draws into its own framebuffer.)
  const EGLint attributes[] = {EGL_RED_SIZE,     8,  EGL_GREEN_SIZE,      8,
                               EGL_BLUE_SIZE,    8,  EGL_ALPHA_SIZE,      8,
                               EGL_DEPTH_SIZE,   24, EGL_STENCIL_SIZE,    8,
                               EGL_SURFACE_TYPE, EGL_PBUFFER_BIT,       EGL_RENDERABLE_TYPE,
                               EGL_OPENGL_BIT,   EGL_NONE};
  EGLConfig config = nullptr;
  EGLint configs = 0;
  if (!eglChooseConfig(m.display, attributes, &config, 1, &configs) || configs < 1)
    fail("no EGL configuration with 8-bit colour, depth and stencil for desktop OpenGL");
  if (!eglBindAPI(EGL_OPENGL_API)) fail("EGL has no desktop OpenGL");
  // MuJoCo 2.2 draws with the compatibility profile (fixed-function calls): EGL's default context.
  m.context = eglCreateContext(m.display, config, EGL_NO_CONTEXT, nullptr);
  if (m.context == EGL_NO_CONTEXT) fail("cannot create an OpenGL context");
  m.make_current();
  m.model = mj_copyModel(nullptr, model);
  m.model->vis.global.offwidth = width;
  m.model->vis.global.offheight = height;
  // Planes (floors, tables) drawn light grey, whatever the simulated model's colour.
  for (int g = 0; g < m.model->ngeom; ++g)
    if (m.model->geom_type[g] == mjGEOM_PLANE) {
      const float light[4] = {0.8F, 0.8F, 0.78F, 1.0F};
      std::memcpy(m.model->geom_rgba + 4 * g, light, sizeof(light));
    }
  // The models have no lights of their own: a brighter headlight than MuJoCo's default.
  for (int i = 0; i < 3; ++i) {
    m.model->vis.headlight.ambient[i] = 0.35F;
    m.model->vis.headlight.diffuse[i] = 0.75F;
  }
  mjv_defaultOption(&m.option);
  mjv_defaultScene(&m.scene);
  mjv_makeScene(m.model, &m.scene, 2000);
  m.scene_made = true;
  mjr_defaultContext(&m.render);
  mjr_makeContext(m.model, &m.render, mjFONTSCALE_100);
  m.render_made = true;
  mjr_setBuffer(mjFB_OFFSCREEN, &m.render);
  if (m.render.currentBuffer != mjFB_OFFSCREEN || m.render.offWidth < width || m.render.offHeight < height)
    throw Error(fmt::format("MuJoCo's renderer: no {} x {} offscreen buffer (got {} x {})", width, height,
                            m.render.offWidth, m.render.offHeight));
}

MujocoRenderer::~MujocoRenderer() = default;

int MujocoRenderer::width() const { return impl_->width; }
int MujocoRenderer::height() const { return impl_->height; }

cv::Mat MujocoRenderer::render(mjData_* data, const RenderCamera& camera, const std::vector<RenderMarker>& markers) {
  auto& m = *impl_;
  if (!data) throw InternalError("MujocoRenderer::render: no data");
  m.make_current();
  mjvCamera cam;
  mjv_defaultCamera(&cam);
  cam.type = mjCAMERA_FREE;
  for (int i = 0; i < 3; ++i) cam.lookat[i] = camera.lookat[static_cast<size_t>(i)];
  cam.distance = camera.distance;
  cam.azimuth = camera.azimuth;
  cam.elevation = camera.elevation;
  mjv_updateScene(m.model, data, &m.option, nullptr, &cam, mjCAT_ALL, &m.scene);
  for (const auto& marker : markers) {
    if (m.scene.ngeom >= m.scene.maxgeom) break;
    mjvGeom* g = m.scene.geoms + m.scene.ngeom;
    const float rgba[4] = {marker.rgba[0], marker.rgba[1], marker.rgba[2], marker.rgba[3]};
    if (marker.shape == RenderMarker::Shape::kSphere) {
      const mjtNum size[3] = {marker.radius, marker.radius, marker.radius};
      const mjtNum pos[3] = {marker.from[0], marker.from[1], marker.from[2]};
      mjv_initGeom(g, mjGEOM_SPHERE, size, pos, nullptr, rgba);
    } else {
      mjv_initGeom(g, mjGEOM_ARROW, nullptr, nullptr, nullptr, rgba);
      const mjtNum from[3] = {marker.from[0], marker.from[1], marker.from[2]};
      const mjtNum to[3] = {marker.to[0], marker.to[1], marker.to[2]};
      mjv_makeConnector(g, mjGEOM_ARROW, marker.radius, from[0], from[1], from[2], to[0], to[1], to[2]);
    }
    g->category = mjCAT_DECOR;
    g->objtype = mjOBJ_UNKNOWN;  // (mjv_initGeom leaves these to its caller)
    g->objid = -1;
    g->segid = -1;
    ++m.scene.ngeom;
  }
  const mjrRect viewport{0, 0, m.width, m.height};
  mjr_render(viewport, &m.scene, &m.render);
  cv::Mat rgb(m.height, m.width, CV_8UC3);
  cv::Mat depth(m.height, m.width, CV_32F);
  mjr_readPixels(rgb.data, depth.ptr<float>(), viewport, &m.render);
  // No skybox: where nothing was drawn (depth 1), a light sky instead of black.
  rgb.setTo(cv::Scalar(235, 240, 245), depth >= 1.0F);
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  cv::flip(bgr, bgr, 0);  // OpenGL's rows start at the bottom
  return bgr;
}

}  // namespace stablebc::envs
