// Image files for the afeis subcommands: OpenCV's imread/imwrite, whose
// failures (a false, an empty image or a cv::Exception) are translated here
// into errors naming the file.
#pragma once

#include <string>

#include <opencv2/core.hpp>

#include "afeis/common/result.hpp"

namespace afeis::app {

// Ok when an image can be written at `path`: check_output_file's checks
// (files.hpp) and an extension OpenCV can encode. Error: "PATH: OpenCV cannot
// write '.xyz' images (give .png or .jpg)", or check_output_file's error.
Status check_image_output(const std::string& path);

// Writes `image` to `path`. Error: "PATH: cannot write the image" (with
// OpenCV's reason when it gave one).
Status write_image(const std::string& path, const cv::Mat& image);

// The colour image at `path`. Error: check_input_file's (a directory, a
// missing file), or "PATH: not an image OpenCV can read".
Result<cv::Mat3b> read_colour_image(const std::string& path);

}  // namespace afeis::app
