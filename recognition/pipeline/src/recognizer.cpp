// The per-frame path and the training datasets.
#include "afeis/pipeline/recognizer.hpp"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "afeis/cnn/mirror.hpp"
#include "afeis/common/data_dir.hpp"
#include "afeis/synth/hand.hpp"

namespace afeis::pipeline {
namespace {

double ms_between(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

void copy_input(const cv::Mat1b& in, std::uint8_t* pixels) {
  for (int y = 0; y < in.rows; ++y) std::copy(in[y], in[y] + in.cols, pixels + y * in.cols);
}

// One rendering thread's reusable state, for SyntheticDataset::get().
struct SynthScratch {
  synth::FrameScratch frame_scratch;
  cv::Mat3b frame;
  std::unique_ptr<segment::Segmenter> segmenter;
};

}  // namespace

// One model of a Recognizer: its network, unknown answer and hand; a
// right-hand model in the left slot sees the mirror image and its classes
// are renamed through the mirror map.
struct Recognizer::Slot {
  Slot(const cnn::Model& model, cnn::Hand reports, const std::vector<std::string>& gestures)
      : classifier(model.network), threshold(model.reject_threshold),
        reject_class(cnn::reject_class_of(model.class_names)), side(reports),
        mirror_input(reports != model.hand), probs(static_cast<std::size_t>(classifier.classes())) {
    map.resize(probs.size());
    for (std::size_t i = 0; i < map.size(); ++i) map[i] = static_cast<int>(i);
    if (mirror_input) {
      const std::vector<int> m = cnn::mirror_labels(gestures);
      std::copy(m.begin(), m.end(), map.begin());
    }
  }
  cnn::Classifier classifier;
  float threshold;
  int reject_class;
  cnn::Hand side;
  bool mirror_input;
  std::vector<int> map;      // reported class i is the network's output map[i]
  std::vector<float> probs;  // the last frame's probabilities, by reported class
  cv::Mat1b flipped;
};

Recognizer::Recognizer(const cnn::Model& model, const segment::SegmentConfig& segmentation, int top_k,
                       const cnn::Model* left)
    : segmenter_(segmentation), names_(model.class_names), top_k_(top_k) {
  // The reject class is the network's last output: the gestures keep their
  // indices and the vocabulary is the gestures alone.
  if (cnn::reject_class_of(model.class_names) >= 0) names_.pop_back();
  slots_.push_back(std::make_unique<Slot>(model, model.hand, names_));
  if (left != nullptr) slots_.push_back(std::make_unique<Slot>(*left, cnn::Hand::kLeft, names_));
}

Recognizer::~Recognizer() = default;

FrameResult Recognizer::recognize(const cv::Mat3b& frame) {
  const auto t0 = std::chrono::steady_clock::now();
  auto hand = segmenter_.run(frame);
  return classify(std::move(hand), ms_between(t0, std::chrono::steady_clock::now()));
}

FrameResult Recognizer::recognize(const cv::Mat3b& frame, std::int64_t t_ms) {
  const auto t0 = std::chrono::steady_clock::now();
  auto hand = segmenter_.run(frame, t_ms);
  return classify(std::move(hand), ms_between(t0, std::chrono::steady_clock::now()));
}

FrameResult Recognizer::classify(std::optional<segment::Segmentation> hand, double segment_ms) {
  FrameResult r;
  const auto t1 = std::chrono::steady_clock::now();
  r.segment_ms = segment_ms;
  if (!hand) return r;
  r.hand = true;
  r.box = hand->box;
  r.mask = hand->mask;
  const int gestures = static_cast<int>(names_.size());
  const Slot* won = nullptr;
  cnn::Prediction won_d;
  int won_best = -1;
  double won_rest = 2.0;
  for (const auto& slot : slots_) {
    const cv::Mat1b* input = &hand->input;
    if (slot->mirror_input) {
      cv::flip(hand->input, slot->flipped, 1);
      input = &slot->flipped;
    }
    const float* p = slot->classifier.classify(input->ptr<std::uint8_t>(), static_cast<int>(input->step));
    for (std::size_t i = 0; i < slot->probs.size(); ++i) slot->probs[i] = p[slot->map[i]];
    const float* q = slot->probs.data();
    const cnn::Prediction d = cnn::decide(q, slot->classifier.classes(), slot->threshold, slot->reject_class);
    // Only gestures are reported as best and in the top list: the reject
    // class is no index into class_names().
    const int best = d.best < gestures ? d.best : static_cast<int>(std::max_element(q, q + gestures) - q);
    // Confidence as the probability left to the other classes, summed: two
    // models both at 1.0f in float still differ there.
    double rest = 0.0;
    for (int i = 0; i < slot->classifier.classes(); ++i) {
      if (i != best) rest += q[i];
    }
    const bool better = won == nullptr || (d.label >= 0 && won_d.label < 0) ||
                        ((d.label >= 0) == (won_d.label >= 0) && rest < won_rest);
    if (better) {
      won = slot.get();
      won_d = d;
      won_best = best;
      won_rest = rest;
    }
  }
  r.classify_ms = ms_between(t1, std::chrono::steady_clock::now());
  const float* p = won->probs.data();
  r.side = won->side;
  r.class_index = won_d.label;
  r.best = won_best;
  r.confidence = p[r.best];
  std::vector<int> order(static_cast<std::size_t>(gestures));
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  const auto k = std::min<std::size_t>(static_cast<std::size_t>(top_k_), order.size());
  std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(k), order.end(),
                    [p](int a, int b) { return p[a] > p[b]; });
  for (std::size_t i = 0; i < k; ++i) r.top.emplace_back(order[i], p[order[i]]);
  return r;
}

bool same_gestures(const cnn::Model& a, const cnn::Model& b) {
  auto gestures = [](const cnn::Model& m) {
    std::vector<std::string> g = m.class_names;
    if (cnn::reject_class_of(g) >= 0) g.pop_back();
    return g;
  };
  return gestures(a) == gestures(b);
}

std::string default_model_path() {
  if (const char* env = std::getenv("AFEIS_MODEL"); env != nullptr && *env != '\0') return env;
  return data_path("models/gestures.afm");
}

SyntheticDataset::SyntheticDataset(const synth::SynthConfig& config,
                                   const segment::SegmentConfig& segmentation, int per_class,
                                   std::uint64_t seed)
    : renderer_(std::make_unique<synth::SceneRenderer>(config)), segmentation_(segmentation),
      per_class_(per_class), seed_(seed) {
  for (const synth::GestureDef& g : synth::gesture_table()) names_.push_back(g.name);
}

SyntheticDataset::~SyntheticDataset() = default;

cnn::Shape SyntheticDataset::shape() const {
  return cnn::Shape{1, segmentation_.output_size, segmentation_.output_size};
}

Status SyntheticDataset::get(std::size_t index, std::uint8_t* pixels, int* label) const {
  *label = static_cast<int>(index / static_cast<std::size_t>(per_class_));
  return draw(index, nullptr, pixels);
}

Result<cv::Mat3b> SyntheticDataset::frame(std::size_t index) const {
  cv::Mat3b frame;
  std::vector<std::uint8_t> pixels(static_cast<std::size_t>(segmentation_.output_size) * segmentation_.output_size);
  Status s = draw(index, &frame, pixels.data());
  if (!s.ok()) return Error{s.message()};
  return frame.clone();
}

Status SyntheticDataset::draw(std::size_t index, cv::Mat3b* frame, std::uint8_t* pixels) const {
  // One scratch per thread and dataset: get() runs on the trainer's threads.
  thread_local std::unique_ptr<SynthScratch> scratch;
  thread_local const SyntheticDataset* owner = nullptr;
  if (scratch == nullptr || owner != this) {
    scratch = std::make_unique<SynthScratch>();
    scratch->segmenter = std::make_unique<segment::Segmenter>(segmentation_);
    owner = this;
  }
  const int gesture = static_cast<int>(index / static_cast<std::size_t>(per_class_));
  for (std::uint64_t attempt = 0; attempt < 16; ++attempt) {
    const std::uint64_t draw = index + attempt * size();
    synth::FrameParams params = synth::draw_frame_params(renderer_->config(), gesture, seed_, draw);
    params.visible = true;
    Status s = renderer_->render(params, &scratch->frame_scratch, &scratch->frame);
    if (!s.ok()) return Error{"synthetic sample " + std::to_string(index) + ": " + s.message()};
    auto hand = scratch->segmenter->run(scratch->frame);
    if (hand) {
      copy_input(hand->input, pixels);
      if (frame != nullptr) *frame = scratch->frame;
      return Status();
    }
  }
  return Error{"synthetic sample " + std::to_string(index) + " (" +
               names_[static_cast<std::size_t>(gesture)] +
               "): no hand found in 16 draws; is the segmentation's colour range the glove's?"};
}

Result<std::optional<cv::Mat1b>> image_to_input(const cv::Mat& image,
                                                const segment::SegmentConfig& segmentation, int size) {
  cv::Mat1b grey;
  cv::Mat3b bgr;
  bool is_grey = image.channels() == 1;
  if (is_grey) {
    grey = image;
  } else {
    bgr = image;
    std::vector<cv::Mat1b> ch;
    cv::split(bgr, ch);
    is_grey = cv::countNonZero(ch[0] != ch[1]) == 0 && cv::countNonZero(ch[1] != ch[2]) == 0;
    if (is_grey) grey = ch[0];
  }
  if (!is_grey) {  // a camera frame
    segment::SegmentConfig c = segmentation;
    c.output_size = size;
    auto hand = segment::segment_reference(bgr, c);
    if (!hand) return std::optional<cv::Mat1b>();
    return std::optional<cv::Mat1b>(hand->input);
  }
  cv::Mat1b mask;  // a silhouette
  cv::threshold(grey, mask, 127, 255, cv::THRESH_BINARY);
  const cv::Rect box = cv::boundingRect(mask);
  if (box.empty()) return std::optional<cv::Mat1b>();
  return std::optional<cv::Mat1b>(segment::to_network_input(mask, box, size));
}

Result<std::unique_ptr<FolderDataset>> FolderDataset::open(const std::string& dir,
                                                           const segment::SegmentConfig& segmentation,
                                                           const std::vector<std::string>* class_names,
                                                           int size) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return Error{dir + ": not a directory of class folders"};
  std::vector<std::string> folders;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    std::error_code kind;  // is_directory() without one throws
    // raw/ holds afeis collect's camera frames beside its silhouettes: not a class.
    if (it->is_directory(kind) && it->path().filename() != kRawFolder) folders.push_back(it->path().filename().string());
  }
  if (ec) return Error{dir + ": " + ec.message()};
  std::sort(folders.begin(), folders.end());
  if (folders.empty()) return Error{dir + ": no class folder (DIR/<class name>/*.png)"};
  std::unique_ptr<FolderDataset> d(new FolderDataset());
  d->segmentation_ = segmentation;
  d->size_ = size;
  d->names_ = class_names != nullptr ? *class_names : folders;
  for (const std::string& folder : folders) {
    const auto it = std::find(d->names_.begin(), d->names_.end(), folder);
    if (it == d->names_.end()) return Error{dir + "/" + folder + ": no class of the model has this name"};
    const int label = static_cast<int>(it - d->names_.begin());
    std::vector<std::string> files;
    for (fs::directory_iterator f(fs::path(dir) / folder, ec), end; !ec && f != end; f.increment(ec)) {
      std::string ext = f->path().extension().string();
      std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
      if (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp") files.push_back(f->path().string());
    }
    // A class folder that cannot be listed is an error, not a class without images.
    if (ec) return Error{dir + "/" + folder + ": " + ec.message()};
    std::sort(files.begin(), files.end());
    for (std::string& f : files) {
      d->files_.push_back(std::move(f));
      d->labels_.push_back(label);
    }
  }
  if (d->files_.empty()) return Error{dir + ": no image in its class folders"};
  return d;
}

Status FolderDataset::get(std::size_t index, std::uint8_t* pixels, int* label) const {
  const std::string& file = files_[index];
  // OpenCV throws for some files (an image of an odd kind); each is this
  // file's error, not the end of the program.
  cv::Mat image;
  Result<std::optional<cv::Mat1b>> input = Error{""};
  try {
    image = cv::imread(file, cv::IMREAD_UNCHANGED);
    if (image.empty()) return Error{file + ": cannot read the image"};
    if (image.depth() != CV_8U) image.convertTo(image, CV_8U, image.depth() == CV_16U ? 1.0 / 257 : 1.0);
    if (image.channels() == 4) cv::cvtColor(image, image, cv::COLOR_BGRA2BGR);
    input = image_to_input(image, segmentation_, size_);
  } catch (const cv::Exception& e) {
    return Error{file + ": cannot read the image (" + e.err + ")"};
  }
  if (!input.ok()) return Error{file + ": " + input.error().message};
  if (!input.value()) return Error{file + ": no hand found (check the glove colour range)"};
  copy_input(**input, pixels);
  *label = labels_[index];
  return Status();
}

}  // namespace afeis::pipeline
