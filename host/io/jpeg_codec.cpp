#include "host/io/jpeg_codec.hpp"

#include <csetjmp>
#include <cstdio>
#include <stdexcept>
// jpeglib.h needs FILE and size_t declared first.
#include <jpeglib.h>

namespace matchboost::io {

namespace {

// libjpeg reports errors through error_exit, which must not return: it longjmps back to
// `guarded`, whose frame (like the bodies it runs) holds no object with a destructor.
struct ErrorManager {
  jpeg_error_mgr base;
  std::jmp_buf jump;
  char message[JMSG_LENGTH_MAX];
};

[[noreturn]] void on_error(j_common_ptr info) {
  auto* errors = reinterpret_cast<ErrorManager*>(info->err);
  errors->base.format_message(info, errors->message);
  std::longjmp(errors->jump, 1);
}

// Level -1 is a warning about damaged data (libjpeg would go on with grey blocks); it is
// an error here. Trace messages (level >= 0) are ignored.
void on_message(j_common_ptr info, int level) {
  if (level < 0) on_error(info);
}

template <class Body>
bool guarded(ErrorManager& errors, Body&& body) {
  if (setjmp(errors.jump)) return false;
  body();
  return true;
}

// A side limit far beyond any dataset's frames, so a forged header cannot ask for gigabytes.
constexpr JDIMENSION kMaxSide = 1u << 15;

}  // namespace

cv::Mat decode_jpeg(std::string_view bytes, const std::string& name) {
  jpeg_decompress_struct info{};
  ErrorManager errors{};
  info.err = jpeg_std_error(&errors.base);
  errors.base.error_exit = on_error;
  errors.base.emit_message = on_message;
  bool too_large = false, cmyk = false;
  const bool header_read = guarded(errors, [&] {
    jpeg_create_decompress(&info);
    jpeg_mem_src(&info, reinterpret_cast<const unsigned char*>(bytes.data()), static_cast<unsigned long>(bytes.size()));
    jpeg_read_header(&info, TRUE);
    too_large = info.image_width > kMaxSide || info.image_height > kMaxSide;
    cmyk = info.jpeg_color_space == JCS_CMYK || info.jpeg_color_space == JCS_YCCK;
    info.out_color_space = info.num_components == 1 ? JCS_GRAYSCALE : JCS_EXT_BGR;
    if (!too_large && !cmyk) jpeg_start_decompress(&info);
  });
  cv::Mat image;
  if (header_read && !too_large && !cmyk)
    image.create(static_cast<int>(info.output_height), static_cast<int>(info.output_width),
                 CV_8UC(info.output_components));
  const bool decoded = header_read && !too_large && !cmyk && guarded(errors, [&] {
    while (info.output_scanline < info.output_height) {
      JSAMPROW row = image.ptr<JSAMPLE>(static_cast<int>(info.output_scanline));
      jpeg_read_scanlines(&info, &row, 1);
    }
    jpeg_finish_decompress(&info);
  });
  jpeg_destroy_decompress(&info);
  const std::string prefix = name + ": not a readable JPEG: ";
  if (too_large) throw std::runtime_error(prefix + std::to_string(info.image_width) + "x" + std::to_string(info.image_height) + " is larger than this reader accepts");
  if (cmyk) throw std::runtime_error(prefix + "CMYK images are not read (convert it to RGB)");
  if (!decoded) throw std::runtime_error(prefix + errors.message);
  return image;
}

}  // namespace matchboost::io
