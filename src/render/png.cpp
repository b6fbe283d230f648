#include <stb/stb_image.h>
#include <stb/stb_image_write.h>

#include <filesystem>
#include <optional>

#include "silodem/core/error.hpp"
#include "silodem/render/render.hpp"

namespace silodem::render {

void writePng(const std::string& path, const Image& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgb.size() != static_cast<std::size_t>(image.width) * image.height * 3)
    throw InputError({path}, "no picture to write (the image is empty)");
  if (!stbi_write_png(path.c_str(), image.width, image.height, 3, image.rgb.data(), image.width * 3))
    throw InputError({path}, "cannot write the picture (does its folder exist, is it writable?)");
}

void savePicture(const std::string& path, const Image& image, const parallel::Context& context) {
  std::optional<std::string> failure;
  if (context.isRoot()) try {
      const auto folder = std::filesystem::path(path).parent_path();
      if (!folder.empty()) std::filesystem::create_directories(folder);
      writePng(path, image);
    } catch (const std::exception& e) {
      failure = e.what();
    }
  if (const auto message = context.firstMessage(failure)) throw InputError({}, *message);
}

Image readPng(const std::string& path) {
  int width = 0, height = 0, channels = 0;
  unsigned char* pixels = stbi_load(path.c_str(), &width, &height, &channels, 3);
  if (!pixels) throw InputError({path}, std::string("cannot read the picture: ") + stbi_failure_reason());
  Image image{width, height, std::vector<std::uint8_t>(pixels, pixels + static_cast<std::size_t>(width) * height * 3)};
  stbi_image_free(pixels);
  return image;
}

}  // namespace silodem::render
