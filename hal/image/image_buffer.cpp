// ImageBuffer: one allocation at init, rows packed (stride = width * bytes per pixel).
#include "stereonav/hal/camera.h"

namespace stereonav::hal {

void ImageBuffer::allocate(int width, int height, PixelFormat format) {
  const std::size_t stride = static_cast<std::size_t>(width < 0 ? 0 : width) * bytes_per_pixel(format);
  const std::size_t bytes = stride * static_cast<std::size_t>(height < 0 ? 0 : height);
  pixels_.reset(bytes == 0 ? nullptr : new std::uint8_t[bytes]());
  view_ = ImageView{pixels_.get(), width, height, stride, format};
}

}  // namespace stereonav::hal
