// The window of `afeis collect`, through OpenCV's highgui loaded at run time.
// Linked into the one `afeis` program, highgui (and Qt 5 under it) would be
// loaded by every service as well: 7 MB more resident memory in each, for a
// window that only the guided capture shows (docs/deploy.md, "What it costs").
#pragma once

#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include "afeis/common/result.hpp"

namespace afeis::app {

class HighGuiWindow {
 public:
  // Loads libopencv_highgui and opens a window titled `title`; the error says
  // what failed (the library, one of its functions, or the window itself).
  static Result<std::unique_ptr<HighGuiWindow>> open(const std::string& title);
  ~HighGuiWindow();  // closes the window; the library stays loaded
  HighGuiWindow(const HighGuiWindow&) = delete;
  HighGuiWindow& operator=(const HighGuiWindow&) = delete;

  void show(const cv::Mat& image);
  // A key pressed within `ms` milliseconds, or -1 (cv::waitKey).
  int wait_key(int ms);
  // The image area's size on the screen; empty if the backend cannot say.
  cv::Rect image_rect();

 private:
  struct Api;
  HighGuiWindow(const Api* api, std::string title) : api_(api), title_(std::move(title)) {}
  const Api* api_;
  std::string title_;
};

}  // namespace afeis::app
