// Writes one small valid input per fuzz target into <folder>/<target>/ (scripts/fuzz.sh
// starts each fuzzer from it): a model and a codebook file of tiny vocabularies, a PFM
// of each kind, a .flo, an .npy of each dtype and a manifest using its whole syntax.

#include "host/io/atomic_file.hpp"
#include "host/io/flo.hpp"
#include "host/io/image_file.hpp"
#include "host/io/npy.hpp"
#include "host/io/pfm.hpp"
#include "host/model/model.hpp"

#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>

namespace {

namespace fs = std::filesystem;
using namespace matchboost;

std::vector<codebook::Codebook> tiny_codebooks() {
  std::vector<codebook::Codebook> codebooks;
  for (const char* name : kBagDescriptorNames) {
    codebook::Codebook c;
    c.descriptor = name;
    c.words = 2;
    c.dims = 2;
    c.centres = {0.0f, 1.0f, 2.0f, 3.0f};
    c.sigma = 0.5f;
    if (c.descriptor == "texton") c.dim_scale = {1.0f, 2.0f};
    codebooks.push_back(c);
  }
  return codebooks;
}

model::Model tiny_model() {
  model::Model m;
  m.codebooks = tiny_codebooks();
  for (auto& rects : m.rectangles) rects.push_back({-1, -1, 1, 2});
  m.stumps.push_back({Representation::sift_words, 0, 1, 0.25f, model::kStumpOne, -model::kStumpOne / 2});
  m.stumps.push_back({Representation::texton_mean, 0, 16, -3.0f, 100, 7});
  m.training_config = "{\"seed\":1}";
  return m;
}

void write(const fs::path& folder, const std::string& name, const std::vector<unsigned char>& bytes) {
  fs::create_directories(folder);
  io::write_file_atomically((folder / name).string(), bytes);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s FOLDER\n", argv[0]);
    return 2;
  }
  try {
    const fs::path root = argv[1];
    write(root / "model_file", "tiny.mbm", model::encode_model(tiny_model()));
    const std::vector<codebook::Codebook> codebooks = tiny_codebooks();
    write(root / "codebook_file", "tiny.mbcb", codebook::encode_codebooks(codebooks));
    fs::create_directories(root / "pfm");
    io::write_pfm((root / "pfm" / "grey.pfm").string(), cv::Mat(2, 3, CV_32FC1, cv::Scalar(1.5f)));
    io::write_pfm((root / "pfm" / "colour.pfm").string(), cv::Mat(2, 1, CV_32FC3, cv::Scalar(1, 2, 3)));
    fs::create_directories(root / "image");
    io::write_png((root / "image" / "grey16.png").string(), cv::Mat(3, 2, CV_16UC1, cv::Scalar(300)));
    io::write_png((root / "image" / "bgra.png").string(), cv::Mat(2, 3, CV_8UC4, cv::Scalar(1, 2, 3, 4)));
    const std::string ppm = "P6\n# seed\n2 1\n255\n\x01\x02\x03\x04\x05\x06";
    write(root / "image", "small.ppm", std::vector<unsigned char>(ppm.begin(), ppm.end()));
    fs::create_directories(root / "flo");
    io::write_flo((root / "flo" / "small.flo").string(), cv::Mat(2, 2, CV_32FC2, cv::Scalar(0.5f, -2.0f)));
    fs::create_directories(root / "npy");
    const std::vector<float> values = {1.0f, -2.0f, 0.5f, 65504.0f, 0.0f, 3.0f};
    io::write_npy((root / "npy" / "f4.npy").string(), io::NpyDtype::float32, {2, 3}, values);
    io::write_npy((root / "npy" / "f2.npy").string(), io::NpyDtype::float16, {3, 1, 2}, values);
    const std::string manifest =
        "# left right name\nBaby1/view1.png Baby1/view5.png baby\n\"with space/l.png\"\t\"a \\\"q\\\" \\\\ r.png\"\n"
        "/abs/a.png b.png # comment\n";
    write(root / "manifest", "pairs.txt", std::vector<unsigned char>(manifest.begin(), manifest.end()));
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz seeds: %s\n", e.what());
    return 1;
  }
}
