// Images and PNG files (plot.h).
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cassert>
#include <cerrno>
#include <cstring>
#include <fstream>

#include "canyon/plot/plot.h"
#include "image_convert.h"

namespace canyon::plot {

Colour Image::At(int x_px, int y_px) const {
  assert(x_px >= 0 && x_px < width_px && y_px >= 0 && y_px < height_px);
  const std::size_t i = (static_cast<std::size_t>(y_px) * static_cast<std::size_t>(width_px) +
                         static_cast<std::size_t>(x_px)) *
                        3;
  return Colour{rgb[i], rgb[i + 1], rgb[i + 2]};
}

Image ImageFromBgr(const cv::Mat& bgr) {
  assert(bgr.type() == CV_8UC3);
  Image image;
  image.width_px = bgr.cols;
  image.height_px = bgr.rows;
  image.rgb.resize(static_cast<std::size_t>(bgr.cols) * static_cast<std::size_t>(bgr.rows) * 3);
  std::size_t i = 0;
  for (int y = 0; y < bgr.rows; ++y) {
    const cv::Vec3b* row = bgr.ptr<cv::Vec3b>(y);
    for (int x = 0; x < bgr.cols; ++x) {
      image.rgb[i++] = row[x][2];
      image.rgb[i++] = row[x][1];
      image.rgb[i++] = row[x][0];
    }
  }
  return image;
}

cv::Mat BgrFromImage(const Image& image) {
  assert(image.rgb.size() ==
         static_cast<std::size_t>(image.width_px) * static_cast<std::size_t>(image.height_px) * 3);
  cv::Mat bgr(image.height_px, image.width_px, CV_8UC3);
  std::size_t i = 0;
  for (int y = 0; y < bgr.rows; ++y) {
    cv::Vec3b* row = bgr.ptr<cv::Vec3b>(y);
    for (int x = 0; x < bgr.cols; ++x) {
      row[x] = cv::Vec3b(image.rgb[i + 2], image.rgb[i + 1], image.rgb[i]);
      i += 3;
    }
  }
  return bgr;
}

std::vector<std::uint8_t> EncodePng(const Image& image) {
  std::vector<std::uint8_t> bytes;
  // libpng through OpenCV writes no time chunk, so the bytes depend on the pixels alone.
  cv::imencode(".png", BgrFromImage(image), bytes, {cv::IMWRITE_PNG_COMPRESSION, 9});
  return bytes;
}

std::string WritePng(const Image& image, const std::string& path) {
  std::vector<std::uint8_t> bytes;
  try {
    bytes = EncodePng(image);
  } catch (const cv::Exception& e) {
    return std::string("cannot encode the PNG: ") + e.what();
  }
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return std::string("cannot create the file: ") + std::strerror(errno);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) return "cannot write the file";
  return "";
}

}  // namespace canyon::plot
