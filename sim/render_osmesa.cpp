// OSMesa backend of the Renderer: an offscreen software GL context (llvmpipe or
// softpipe, no display, no GPU). OSMesa is gone from Mesa 25.1 onwards; an EGL
// surfaceless backend (eglGetPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA) + a
// pbuffer-less context + an FBO) can replace this file: everything it draws is in
// GlScene (sim/render_scene.cpp), which only needs a current GL 1.x/2.x context.
#include "sim/render.hpp"
#include "sim/render_scene.hpp"

#include <GL/osmesa.h>
#include <GL/gl.h>

#include <cstring>
#include <stdexcept>

namespace explore {
namespace {

class OsmesaRenderer final : public Renderer {
 public:
  OsmesaRenderer(const World& world, const RenderParams& params)
      : params_(params),
        width_(checkedSize(params.width, params.height)),
        height_(params.height),
        buffer_(static_cast<std::size_t>(params.width) * params.height * 4) {
    ctx_ = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, nullptr);
    if (!ctx_) throw std::runtime_error("render: cannot create an OSMesa context");
    makeCurrent();
    scene_ = std::make_unique<render::GlScene>(world, params);
  }

  // Checked before the buffer is allocated (members initialise in order: width_ first).
  static int checkedSize(int width, int height) {
    if (width < 16 || height < 16 || width > 8192 || height > 8192)
      throw std::runtime_error("render: image size " + std::to_string(width) + "x" + std::to_string(height) +
                               " is outside 16..8192 (render.width/height)");
    return width;
  }

  ~OsmesaRenderer() override {
    makeCurrent();
    scene_.reset();
    OSMesaDestroyContext(ctx_);
  }

  Image render(const SnapshotData& data, ViewKind view) override {
    makeCurrent();
    const render::Camera cam = render::makeCamera(scene_->box(), view, width_, height_);
    scene_->draw(data, view, cam);
    glFinish();  // OSMesa fills the buffer only once GL is done
    Image img;
    img.width = width_;
    img.height = height_;
    img.rgb.resize(static_cast<std::size_t>(width_) * height_ * 3);
    for (int y = 0; y < height_; ++y) {
      const std::uint8_t* src = &buffer_[static_cast<std::size_t>(height_ - 1 - y) * width_ * 4];
      std::uint8_t* dst = &img.rgb[static_cast<std::size_t>(y) * width_ * 3];
      for (int x = 0; x < width_; ++x) {
        dst[3 * x + 0] = src[4 * x + 0];
        dst[3 * x + 1] = src[4 * x + 1];
        dst[3 * x + 2] = src[4 * x + 2];
      }
    }
    render::drawHeader(img, data, view);
    if (cam.orthographic) render::drawScaleBar(img, cam);
    return img;
  }

 private:
  void makeCurrent() {
    if (!OSMesaMakeCurrent(ctx_, buffer_.data(), GL_UNSIGNED_BYTE, width_, height_))
      throw std::runtime_error("render: OSMesaMakeCurrent failed");
  }

  RenderParams params_;
  int width_, height_;
  std::vector<std::uint8_t> buffer_;  // RGBA, bottom row first
  OSMesaContext ctx_ = nullptr;
  std::unique_ptr<render::GlScene> scene_;
};

}  // namespace

std::unique_ptr<Renderer> makeOsmesaRenderer(const World& world, const RenderParams& params) {
  return std::make_unique<OsmesaRenderer>(world, params);
}

}  // namespace explore
