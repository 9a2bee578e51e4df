#include "host/io/png_codec.hpp"

#include <png.h>

#include <cstring>
#include <stdexcept>

namespace matchboost::io {

namespace {

// libpng reports errors by longjmp to the setjmp of the call that failed. Every libpng
// call below runs inside `guarded`, whose frame holds no object with a destructor, so the
// jump skips none; the message reaches the caller through `Session::error`.
struct Session {
  png_structp png = nullptr;
  png_infop info = nullptr;
  char error[256] = {};
};

void on_error(png_structp png, png_const_charp message) {
  auto* session = static_cast<Session*>(png_get_error_ptr(png));
  std::strncpy(session->error, message, sizeof(session->error) - 1);
  png_longjmp(png, 1);
}

// Warnings (an sRGB profile libpng finds odd, a text chunk it skips) change no pixel.
void on_warning(png_structp, png_const_charp) {}

template <class Body>
bool guarded(Session& session, Body&& body) {
  if (setjmp(png_jmpbuf(session.png))) return false;
  body();
  return true;
}

struct MemorySource {
  std::string_view bytes;
  std::size_t offset = 0;
};

void read_from_memory(png_structp png, png_bytep out, png_size_t count) {
  auto* source = static_cast<MemorySource*>(png_get_io_ptr(png));
  if (count > source->bytes.size() - source->offset) png_error(png, "the file ends inside the image data");
  std::memcpy(out, source->bytes.data() + source->offset, count);
  source->offset += count;
}

void append_to_vector(png_structp png, png_bytep data, png_size_t count) {
  auto* sink = static_cast<std::vector<unsigned char>*>(png_get_io_ptr(png));
  sink->insert(sink->end(), data, data + count);
}

void flush_nothing(png_structp) {}

// The decoder's largest accepted side: far beyond any dataset's frames, small enough that
// a forged header cannot ask for gigabytes.
constexpr png_uint_32 kMaxSide = 1u << 15;

std::vector<png_bytep> row_pointers(cv::Mat& image) {
  std::vector<png_bytep> rows(static_cast<std::size_t>(image.rows));
  for (int y = 0; y < image.rows; ++y) rows[static_cast<std::size_t>(y)] = image.ptr<png_byte>(y);
  return rows;
}

}  // namespace

cv::Mat decode_png(std::string_view bytes, const std::string& name) {
  const auto fail = [&](const std::string& why) { return std::runtime_error(name + ": not a readable PNG: " + why); };
  Session session;
  session.png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &session, on_error, on_warning);
  if (!session.png) throw fail("libpng could not allocate its reader");
  session.info = png_create_info_struct(session.png);
  MemorySource source{bytes};
  png_uint_32 width = 0, height = 0;
  int channels = 0, depth = 0;
  const bool header_read = session.info && guarded(session, [&] {
    png_set_user_limits(session.png, kMaxSide, kMaxSide);
    png_set_read_fn(session.png, &source, read_from_memory);
    png_read_info(session.png, session.info);
    const int colour_type = png_get_color_type(session.png, session.info);
    const int stored_depth = png_get_bit_depth(session.png, session.info);
    if (colour_type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(session.png);
    if (colour_type == PNG_COLOR_TYPE_GRAY && stored_depth < 8) png_set_expand_gray_1_2_4_to_8(session.png);
    const bool transparency = png_get_valid(session.png, session.info, PNG_INFO_tRNS) != 0;
    if (transparency) png_set_tRNS_to_alpha(session.png);
    // Grey with alpha becomes BGRA, as OpenCV reads it: no two-channel images downstream.
    if (colour_type == PNG_COLOR_TYPE_GRAY_ALPHA || (colour_type == PNG_COLOR_TYPE_GRAY && transparency))
      png_set_gray_to_rgb(session.png);
    if (stored_depth == 16) png_set_swap(session.png);
    png_set_bgr(session.png);
    png_set_interlace_handling(session.png);
    png_read_update_info(session.png, session.info);
    width = png_get_image_width(session.png, session.info);
    height = png_get_image_height(session.png, session.info);
    channels = png_get_channels(session.png, session.info);
    depth = png_get_bit_depth(session.png, session.info);
  });
  cv::Mat image;
  std::vector<png_bytep> rows;
  if (header_read) {
    image.create(static_cast<int>(height), static_cast<int>(width), CV_MAKETYPE(depth == 16 ? CV_16U : CV_8U, channels));
    rows = row_pointers(image);
  }
  const bool decoded = header_read && guarded(session, [&] {
    png_read_image(session.png, rows.data());
    png_read_end(session.png, nullptr);
  });
  png_destroy_read_struct(&session.png, session.info ? &session.info : nullptr, nullptr);
  if (!decoded) throw fail(session.error[0] ? session.error : "libpng could not allocate its reader");
  return image;
}

std::vector<unsigned char> encode_png(const cv::Mat& image, const std::string& name) {
  const int channels = image.channels();
  if ((image.depth() != CV_8U && image.depth() != CV_16U) || channels < 1 || channels > 4 || image.empty())
    throw std::runtime_error(name + ": cannot encode a " + std::to_string(image.cols) + "x" +
                             std::to_string(image.rows) + " " + cv::typeToString(image.type()) + " image as PNG");
  static constexpr int kColourType[] = {PNG_COLOR_TYPE_GRAY, PNG_COLOR_TYPE_GRAY_ALPHA, PNG_COLOR_TYPE_RGB,
                                        PNG_COLOR_TYPE_RGB_ALPHA};
  cv::Mat source = image.isContinuous() ? image : image.clone();
  std::vector<png_bytep> rows = row_pointers(source);
  std::vector<unsigned char> bytes;
  Session session;
  session.png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &session, on_error, on_warning);
  if (!session.png) throw std::runtime_error(name + ": libpng could not allocate its writer");
  session.info = png_create_info_struct(session.png);
  const bool encoded = session.info && guarded(session, [&] {
    png_set_write_fn(session.png, &bytes, append_to_vector, flush_nothing);
    png_set_IHDR(session.png, session.info, static_cast<png_uint_32>(source.cols), static_cast<png_uint_32>(source.rows),
                 image.depth() == CV_16U ? 16 : 8, kColourType[channels - 1], PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    // Fast compression: outputs are written once per pair in batch runs, read rarely.
    png_set_compression_level(session.png, 3);
    png_write_info(session.png, session.info);
    if (channels >= 3) png_set_bgr(session.png);
    if (image.depth() == CV_16U) png_set_swap(session.png);
    png_write_image(session.png, rows.data());
    png_write_end(session.png, nullptr);
  });
  png_destroy_write_struct(&session.png, session.info ? &session.info : nullptr);
  if (!encoded) throw std::runtime_error(name + ": libpng could not encode the image: " + session.error);
  return bytes;
}

}  // namespace matchboost::io
