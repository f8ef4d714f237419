#include "highgui_window.hpp"

#include <dlfcn.h>

#include <cstdio>
#include <type_traits>

#include <opencv2/core/version.hpp>
#include <opencv2/highgui.hpp>  // declarations and constants only: nothing here links to it

namespace afeis::app {

// highgui's functions by their C++ (Itanium ABI) names, as the program would
// have called them had it been linked: the signatures are highgui.hpp's.
struct HighGuiWindow::Api {
  void (*named_window)(const std::string&, int);
  void (*imshow)(const std::string&, const cv::_InputArray&);
  int (*wait_key)(int);
  cv::Rect (*window_image_rect)(const std::string&);
  void (*destroy_all_windows)();
};

Result<std::unique_ptr<HighGuiWindow>> HighGuiWindow::open(const std::string& title) {
  // The pointers' types are the declarations' (the symbol names are not checked
  // by the compiler, but a missing one is an error at open()).
  static_assert(std::is_same_v<decltype(Api::named_window), decltype(&cv::namedWindow)>);
  static_assert(std::is_same_v<decltype(Api::wait_key), decltype(&cv::waitKey)>);
  static_assert(std::is_same_v<decltype(Api::window_image_rect), decltype(&cv::getWindowImageRect)>);
  static_assert(std::is_same_v<decltype(Api::destroy_all_windows), decltype(&cv::destroyAllWindows)>);
  static_assert(std::is_same_v<decltype(Api::imshow),
                               void (*)(const cv::String&, cv::InputArray)>);
  // Loaded once per process; the first attempt's error is kept.
  static const Result<Api> api = []() -> Result<Api> {
    char soname[64];
    std::snprintf(soname, sizeof soname, "libopencv_highgui.so.%d%02d", CV_VERSION_MAJOR, CV_VERSION_MINOR);
    void* lib = ::dlopen(soname, RTLD_NOW | RTLD_LOCAL);
    if (lib == nullptr) return Error{std::string(soname) + ": " + ::dlerror()};
    Api a{};
    const auto bind = [&](auto* fn, const char* symbol) -> bool {
      *fn = reinterpret_cast<std::remove_pointer_t<decltype(fn)>>(::dlsym(lib, symbol));
      return *fn != nullptr;
    };
    struct Symbol {
      bool ok;
      const char* name;
    };
    for (const Symbol& s : {
             Symbol{bind(&a.named_window, "_ZN2cv11namedWindowERKNSt7__cxx1112basic_stringIcSt11char_traitsIcESaIcEEEi"),
                    "cv::namedWindow"},
             Symbol{bind(&a.imshow, "_ZN2cv6imshowERKNSt7__cxx1112basic_stringIcSt11char_traitsIcESaIcEEERKNS_11_InputArrayE"),
                    "cv::imshow"},
             Symbol{bind(&a.wait_key, "_ZN2cv7waitKeyEi"), "cv::waitKey"},
             Symbol{bind(&a.window_image_rect,
                         "_ZN2cv18getWindowImageRectERKNSt7__cxx1112basic_stringIcSt11char_traitsIcESaIcEEE"),
                    "cv::getWindowImageRect"},
             Symbol{bind(&a.destroy_all_windows, "_ZN2cv17destroyAllWindowsEv"), "cv::destroyAllWindows"},
         }) {
      if (!s.ok) return Error{std::string(soname) + ": no " + s.name};
    }
    return a;
  }();
  if (!api.ok()) return api.error();
  try {
    api->named_window(title, cv::WINDOW_AUTOSIZE);
  } catch (const cv::Exception& e) {
    return Error{e.err};
  }
  return std::unique_ptr<HighGuiWindow>(new HighGuiWindow(&*api, title));
}

HighGuiWindow::~HighGuiWindow() {
  try {
    api_->destroy_all_windows();
  } catch (const cv::Exception&) {
  }
}

void HighGuiWindow::show(const cv::Mat& image) { api_->imshow(title_, image); }

int HighGuiWindow::wait_key(int ms) { return api_->wait_key(ms); }

cv::Rect HighGuiWindow::image_rect() {
  try {
    return api_->window_image_rect(title_);
  } catch (const cv::Exception&) {
    return {};
  }
}

}  // namespace afeis::app
