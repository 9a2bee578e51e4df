#pragma once
// What the command-line tests run on: small generated datasets of each mode in layouts
// `matchboost eval` reads, a seeded random model, and the program itself.

#include <filesystem>
#include <string>

namespace matchboost::testing {

// Under `folder`, each of width x height:
//   stereo/bull/{left,right,ground}.png  Middlebury 2001: the left image is the right one
//                                        moved `shift` px right (ground truth 8 x shift)
//   flow/Shift/frame10.png, frame11.png, flow10.flo  Middlebury flow: moved by (shift, 0)
//   change/{train,eval}/{A,B,label}/p.png  LEVIR-CD: a bright 16 x 16 square appears
// and model.mbm, a random model of `stumps` stumps over 8-word vocabularies drawn from
// the right image. Needs width and height of at least 27.
void write_cli_datasets(const std::filesystem::path& folder, int width, int height, int shift, int stumps);

// Runs `matchboost ARGUMENTS` with stdout and stderr into `output`; returns the exit
// status (-1 when it did not exit).
int run_matchboost(const std::string& arguments, const std::filesystem::path& log, std::string* output);

}  // namespace matchboost::testing
