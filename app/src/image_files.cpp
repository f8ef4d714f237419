// OpenCV's image files, each call's exception caught and translated once.
#include "image_files.hpp"

#include <filesystem>

#include <opencv2/imgcodecs.hpp>

#include "afeis/common/files.hpp"

namespace afeis::app {

Status check_image_output(const std::string& path) {
  AFEIS_CHECK(check_output_file(path));
  bool can = false;
  try {
    can = cv::haveImageWriter(path);
  } catch (const cv::Exception&) {
    can = false;
  }
  if (!can) {
    const std::string ext = std::filesystem::path(path).extension().string();
    return Error{path + ": OpenCV cannot write " + (ext.empty() ? std::string("images without an extension")
                                                                : "'" + ext + "' images") +
                 " (give .png or .jpg)"};
  }
  return Status::Ok();
}

Status write_image(const std::string& path, const cv::Mat& image) {
  try {
    if (!cv::imwrite(path, image)) return Error{path + ": cannot write the image"};
  } catch (const cv::Exception& e) {
    return Error{path + ": cannot write the image (" + e.err + ")"};
  }
  return Status::Ok();
}

Result<cv::Mat3b> read_colour_image(const std::string& path) {
  AFEIS_CHECK(check_input_file(path));
  cv::Mat image;
  try {
    image = cv::imread(path, cv::IMREAD_COLOR);
  } catch (const cv::Exception& e) {
    return Error{path + ": not an image OpenCV can read (" + e.err + ")"};
  }
  if (image.empty()) return Error{path + ": not an image OpenCV can read"};
  return cv::Mat3b(image);
}

}  // namespace afeis::app
