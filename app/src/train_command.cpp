// afeis train and afeis eval: the gesture CNN on synthetic frames or on a
// folder of images, with curves, a confusion matrix and the unknown-input
// threshold.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <optional>
#include <sstream>
#include <tuple>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "afeis/cnn/classifier.hpp"
#include "afeis/cnn/mirror.hpp"
#include "afeis/cnn/model_file.hpp"
#include "afeis/cnn/shapes.hpp"
#include "afeis/cnn/train.hpp"
#include "afeis/interpreter/confusion.hpp"
#include "afeis/interpreter/interpreter.hpp"
#include "afeis/interpreter/keymap.hpp"
#include "afeis/pipeline/recognizer.hpp"
#include "commands.hpp"
#include "afeis/common/files.hpp"
#include "afeis/common/flags.hpp"
#include "image_files.hpp"
#include "model_check.hpp"

namespace afeis::app {
namespace {

namespace cnn = afeis::cnn;
namespace rec = afeis::pipeline;

// Training and evaluation seeds differ by default, so that `afeis eval`
// without --seed measures data never used in training (kEvalSeed:
// model_check.hpp).
constexpr const char* kTrainSeed = "1";
// --init's defaults when --epochs and --lr are not given (docs/recognition.md,
// "Fine-tuning"): a third of a from-scratch run's learning rate, fewer epochs,
// and at least kInitMinSteps optimizer steps however few the images.
constexpr int kInitEpochs = 15;
constexpr std::size_t kInitMinSteps = 200;
constexpr float kInitLearningRate = 1e-3f;

std::string duration(double s) {
  const long t = std::lround(std::max(0.0, s));
  std::ostringstream o;
  if (t >= 3600) o << t / 3600 << "h";
  if (t >= 60) o << (t / 60) % 60 << "m";
  o << t % 60 << "s";
  return o.str();
}

// A progress bar on stderr: redrawn in place on a terminal, a line every
// `every` calls otherwise (logs stay readable).
class Progress {
 public:
  explicit Progress(std::string what) : what_(std::move(what)), tty_(::isatty(2) != 0) {}
  void show(double fraction, const std::string& text, bool final_line = false) {
    const int width = 30, full = static_cast<int>(std::lround(fraction * width));
    std::string bar = "[" + std::string(static_cast<std::size_t>(full), '#') +
                      std::string(static_cast<std::size_t>(width - full), '-') + "]";
    std::ostringstream line;
    line << what_ << " " << bar << " " << std::setw(3) << std::lround(fraction * 100) << "% " << text;
    if (tty_) {
      std::cerr << "\r" << line.str() << "\x1b[K" << (final_line ? "\n" : "") << std::flush;
    } else if (final_line) {
      std::cerr << line.str() << "\n";
    }
  }

 private:
  std::string what_;
  bool tty_;
};

struct DataFlags {
  std::string data;
  int per_class = 0;
  std::uint64_t seed = 0;
  segment::SegmentConfig segmentation;
  bool mirror = false;  // --mirror: every image mirrored, labels by the mirror map (left-hand data)
};

// Reads --data/--per-class/--seed/--segmentation.
Result<DataFlags> data_flags(const Flags& flags) {
  DataFlags d;
  if (!flags.has("data")) return Error{"missing --data DIR|synthetic"};
  d.data = *flags.get("data");
  auto per_class = flags.get_int("per-class", 1, 100000);
  if (!per_class.ok()) return per_class.error();
  d.per_class = static_cast<int>(*per_class);
  auto seed = flags.get_int("seed", 0, INT64_MAX);
  if (!seed.ok()) return seed.error();
  d.seed = static_cast<std::uint64_t>(*seed);
  if (flags.has("segmentation")) {
    auto c = segment::read_segment_config(*flags.get("segmentation"));
    if (!c.ok()) return Error{"--segmentation " + c.error().message};
    d.segmentation = c.value();
  }
  d.mirror = flags.has("mirror");
  return d;
}

// The dataset the flags name, held in memory (rendered or read once), and
// where it came from (to show a sample's frame or file).
struct LoadedData {
  std::unique_ptr<cnn::Dataset> source;
  cnn::InMemoryDataset samples;
};
Result<LoadedData> load_data(const DataFlags& d, const std::vector<std::string>* class_names, int threads) {
  std::unique_ptr<cnn::Dataset> source;
  if (d.data == "synthetic") {
    source = std::make_unique<rec::SyntheticDataset>(synth::SynthConfig{}, d.segmentation, d.per_class, d.seed);
    std::cerr << "rendering " << source->size() << " synthetic frames (" << d.per_class
              << " per gesture, seed " << d.seed << ") through the segmentation...\n";
  } else {
    auto folder = rec::FolderDataset::open(d.data, d.segmentation, class_names);
    if (!folder.ok()) return folder.error();
    source = std::move(folder.value());
    std::cerr << "reading " << source->size() << " images of " << d.data << "...\n";
  }
  const auto t0 = std::chrono::steady_clock::now();
  // --mirror: the right hand's images as the left hand's (cnn/mirror.hpp).
  const cnn::MirroredDataset mirrored(*source);
  if (d.mirror) std::cerr << "  mirrored left-right as left-hand data (point_left <-> point_right, thumb_left <-> thumb_right)\n";
  auto copy = cnn::InMemoryDataset::copy_of(d.mirror ? static_cast<const cnn::Dataset&>(mirrored) : *source, threads);
  if (!copy.ok()) return copy.error();
  std::cerr << "  " << copy->size() << " samples in "
            << duration(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()) << "\n";
  return LoadedData{std::move(source), std::move(copy.value())};
}

// Every wrongly classified sample of `e` into `dir`: the network's input as
// TRUE_as_PREDICTED_INDEX.png (4x, nearest) and, for synthetic data, the
// camera frame beside it (..._frame.jpg); for an image folder the file name
// is listed in DIR/errors.csv. Returns how many were written.
Result<int> write_errors(const cnn::Evaluation& e, const LoadedData& data,
                         const std::vector<std::string>& names, const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return Error{dir + ": cannot create (" + ec.message() + ")"};
  const auto* synthetic = dynamic_cast<const rec::SyntheticDataset*>(data.source.get());
  const auto* folder = dynamic_cast<const rec::FolderDataset*>(data.source.get());
  const cnn::Shape shape = data.samples.shape();
  std::ofstream csv(dir + "/errors.csv");
  if (!csv) return Error{dir + "/errors.csv: cannot write"};
  csv << "index,true,predicted,confidence,image,source\n";
  int written = 0;
  for (std::size_t i = 0; i < e.labels.size(); ++i) {
    if (e.predicted[i] == e.labels[i]) continue;
    cv::Mat1b input(shape.h, shape.w);
    int label = 0;
    Status s = data.samples.get(i, input.ptr<std::uint8_t>(), &label);
    if (!s.ok()) return Error{s.message()};
    const std::string stem = dir + "/" + names[static_cast<std::size_t>(e.labels[i])] + "_as_" +
                             names[static_cast<std::size_t>(e.predicted[i])] + "_" + std::to_string(i);
    cv::Mat1b big;
    cv::resize(input * 255, big, cv::Size(), 4, 4, cv::INTER_NEAREST);
    AFEIS_CHECK(write_image(stem + ".png", big));
    std::string from;
    if (synthetic != nullptr) {
      auto frame = synthetic->frame(i);
      if (!frame.ok()) return frame.error();
      from = stem + "_frame.jpg";
      AFEIS_CHECK(write_image(from, frame.value()));
    } else if (folder != nullptr) {
      from = folder->file(i);
    }
    csv << i << ',' << names[static_cast<std::size_t>(e.labels[i])] << ','
        << names[static_cast<std::size_t>(e.predicted[i])] << ',' << e.confidence[i] << ',' << stem
        << ".png," << from << "\n";
    ++written;
  }
  csv.close();
  if (!csv) return Error{dir + "/errors.csv: cannot write"};
  return written;
}

// Loss and accuracy per epoch (train and validation) as a PNG: the paper's
// figure of loss and accuracy during training.
cv::Mat3b draw_curves(const cnn::TrainHistory& h) {
  const int W = 900, H = 420, pad = 50;
  cv::Mat3b img(H, W, cv::Vec3b(255, 255, 255));
  const int n = static_cast<int>(h.epochs.size());
  if (n == 0) return img;
  double max_loss = 1e-9;
  for (const auto& e : h.epochs) max_loss = std::max({max_loss, e.train_loss, e.val_loss});
  auto px = [&](int i, double v, double vmax, int x0, int w) {
    const double fx = n == 1 ? 0.5 : static_cast<double>(i) / (n - 1);
    return cv::Point(x0 + static_cast<int>(fx * w), H - pad - static_cast<int>(v / vmax * (H - 2 * pad)));
  };
  const int w = (W - 3 * pad) / 2;
  for (int panel = 0; panel < 2; ++panel) {
    const int x0 = pad + panel * (w + pad);
    cv::rectangle(img, cv::Rect(x0, pad, w, H - 2 * pad), cv::Scalar(180, 180, 180));
    cv::putText(img, panel == 0 ? "loss" : "accuracy", {x0, pad - 15}, cv::FONT_HERSHEY_SIMPLEX, 0.6,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    for (int i = 1; i < n; ++i) {
      const auto& a = h.epochs[static_cast<std::size_t>(i - 1)];
      const auto& b = h.epochs[static_cast<std::size_t>(i)];
      const double vmax = panel == 0 ? max_loss : 1.0;
      cv::line(img, px(i - 1, panel == 0 ? a.train_loss : a.train_accuracy, vmax, x0, w),
               px(i, panel == 0 ? b.train_loss : b.train_accuracy, vmax, x0, w), cv::Scalar(200, 90, 20), 2,
               cv::LINE_AA);
      cv::line(img, px(i - 1, panel == 0 ? a.val_loss : a.val_accuracy, vmax, x0, w),
               px(i, panel == 0 ? b.val_loss : b.val_accuracy, vmax, x0, w), cv::Scalar(20, 120, 230), 2,
               cv::LINE_AA);
    }
    cv::putText(img, "epoch 1.." + std::to_string(n), {x0 + w - 110, H - pad + 20}, cv::FONT_HERSHEY_SIMPLEX,
                0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  cv::putText(img, "blue: training (augmented)   orange: validation", {pad, H - 12}, cv::FONT_HERSHEY_SIMPLEX,
              0.5, cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
  return img;
}

// The confusion matrix as a heat map, true class down, predicted across.
cv::Mat3b draw_confusion(const cnn::Evaluation& e, const std::vector<std::string>& names) {
  const int k = e.classes, cell = 14, left = 110, top = 110;
  cv::Mat3b img(top + k * cell + 10, left + k * cell + 10, cv::Vec3b(255, 255, 255));
  for (int t = 0; t < k; ++t) {
    std::int64_t row = 0;
    for (int p = 0; p < k; ++p) row += e.confusion[static_cast<std::size_t>(t * k + p)];
    for (int p = 0; p < k; ++p) {
      const double share = row ? static_cast<double>(e.confusion[static_cast<std::size_t>(t * k + p)]) / static_cast<double>(row) : 0;
      // Right: white to dark blue; wrong: any share shows in red.
      const cv::Scalar c = t == p ? cv::Scalar(255 - 155 * share, 255 - 200 * share, 255 - 230 * share)
                                  : (share > 0 ? cv::Scalar(60, 60, 255 - 80 * share) : cv::Scalar(255, 255, 255));
      cv::rectangle(img, cv::Rect(left + p * cell, top + t * cell, cell - 1, cell - 1), c, cv::FILLED);
    }
    cv::putText(img, names[static_cast<std::size_t>(t)], {4, top + t * cell + cell - 3}, cv::FONT_HERSHEY_PLAIN,
                0.8, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  cv::putText(img, "true class (rows) vs predicted (columns); red: errors", {left, 30}, cv::FONT_HERSHEY_SIMPLEX,
              0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  return img;
}

// Accuracy, per-class error and the worst confusions.
void print_summary(const cnn::Evaluation& e, const std::vector<std::string>& names) {
  const bool reject = cnn::reject_class_of(names) >= 0;
  const int classes = e.classes - (reject ? 1 : 0);
  std::cout << "accuracy " << std::fixed << std::setprecision(4) << e.accuracy << " on " << e.samples
            << " samples, " << classes << " classes" << (reject ? " + the reject class" : "") << " (mean loss "
            << e.loss << ")\n";
  const std::vector<double> err = e.class_error();
  std::vector<int> order(err.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::sort(order.begin(), order.end(), [&err](int a, int b) { return err[a] > err[b]; });
  std::cout << "per-class error (worst first):";
  for (std::size_t i = 0; i < order.size(); ++i) {
    if (i % 6 == 0) std::cout << "\n ";
    std::cout << " " << std::setw(12) << names[static_cast<std::size_t>(order[i])] << " "
              << std::setprecision(3) << err[static_cast<std::size_t>(order[i])];
  }
  std::cout << "\nworst confusions (true -> predicted: count):\n";
  std::vector<std::pair<std::int64_t, int>> off;
  for (int t = 0; t < e.classes; ++t) {
    for (int p = 0; p < e.classes; ++p) {
      const std::int64_t c = e.confusion[static_cast<std::size_t>(t * e.classes + p)];
      if (t != p && c > 0) off.emplace_back(c, t * e.classes + p);
    }
  }
  std::sort(off.rbegin(), off.rend());
  if (off.empty()) std::cout << "  none\n";
  for (std::size_t i = 0; i < std::min<std::size_t>(10, off.size()); ++i) {
    std::cout << "  " << names[static_cast<std::size_t>(off[i].second / e.classes)] << " -> "
              << names[static_cast<std::size_t>(off[i].second % e.classes)] << ": " << off[i].first << "\n";
  }
}

// The JSON line: `fields` (each followed by a comma) first, then accuracy,
// classes and samples. With a reject class (the last of `names`) "classes"
// counts the gestures.
void print_json(const cnn::Evaluation& e, const std::vector<std::string>& names, const std::string& fields = "") {
  const int classes = e.classes - (cnn::reject_class_of(names) >= 0 ? 1 : 0);
  std::cout << "{" << fields << "\"accuracy\":" << std::fixed << std::setprecision(4) << e.accuracy
            << ",\"classes\":" << classes << ",\"samples\":" << e.samples << "}\n";
}

// Accuracy, per-class error and the worst confusions; the last line JSON.
void print_evaluation(const cnn::Evaluation& e, const std::vector<std::string>& names) {
  print_summary(e, names);
  print_json(e, names);
}

// The model's confusion matrix for the pair analysis.
interpreter::ConfusionMatrix confusion_matrix(const cnn::Evaluation& e, const std::vector<std::string>& names) {
  interpreter::ConfusionMatrix m;
  m.names = names;
  m.counts = e.confusion;
  m.reject = cnn::reject_class_of(names);
  return m;
}

// afeis eval's table of every gesture (worst first) and its most confused
// pairs (both ways); returns their JSON fields, "per_class" and "confused"
// (every pair confused at least once), each followed by a comma.
std::string print_per_gesture(const interpreter::ConfusionMatrix& m) {
  std::vector<interpreter::ClassAccuracy> rows = interpreter::per_class(m);
  std::stable_sort(rows.begin(), rows.end(), [](const auto& a, const auto& b) {
    return a.correct_share() < b.correct_share();
  });
  std::cout << "per gesture (worst first):\n  " << std::left << std::setw(12) << "gesture" << std::right
            << std::setw(8) << "samples" << std::setw(10) << "correct" << "  most common wrong answer\n";
  std::ostringstream json;
  json << "\"per_class\":[";
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const interpreter::ClassAccuracy& r = rows[i];
    std::cout << "  " << std::left << std::setw(12) << r.gesture << std::right << std::setw(8) << r.samples
              << std::setw(8) << std::fixed << std::setprecision(1) << 100.0 * r.correct_share() << " %  ";
    if (r.wrong_count > 0) {
      std::cout << r.wrong << " (" << r.wrong_count << ")\n";
    } else {
      std::cout << "-\n";
    }
    json << (i ? "," : "") << "{\"gesture\":" << interpreter::json_string(r.gesture) << ",\"samples\":" << r.samples
         << ",\"correct\":" << interpreter::json_number(r.correct_share())
         << ",\"wrong\":" << (r.wrong_count > 0 ? interpreter::json_string(r.wrong) : "null") << "}";
  }
  json << "],\"confused\":[";
  const std::vector<interpreter::ConfusedPair> pairs = interpreter::confused_pairs(m);
  std::cout << "most confused pairs (both ways, share of the pair's samples):\n";
  if (pairs.empty()) std::cout << "  none\n";
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const interpreter::ConfusedPair& p = pairs[i];
    if (i < 10) {
      std::cout << "  " << p.a << " <-> " << p.b << ": " << interpreter::percent(p.rate()) << " (" << p.a << " as "
                << p.b << " " << p.a_as_b << ", " << p.b << " as " << p.a << " " << p.b_as_a << ", of " << p.samples
                << ")\n";
    }
    json << (i ? "," : "") << "{\"a\":" << interpreter::json_string(p.a) << ",\"b\":" << interpreter::json_string(p.b)
         << ",\"a_as_b\":" << p.a_as_b << ",\"b_as_a\":" << p.b_as_a << ",\"samples\":" << p.samples
         << ",\"rate\":" << interpreter::json_number(p.rate()) << "}";
  }
  json << "],";
  return json.str();
}

// The unknown-input trade-off of `e` (gestures, any with the reject class's
// label left out) against `others` (non-gesture silhouettes) at `thresholds`:
// false rejects, false accepts and errors of accepted gestures.
std::vector<cnn::RejectPoint> trade_off(const cnn::Evaluation& e, const cnn::Evaluation& others, int reject_class,
                                        const std::vector<float>& thresholds) {
  std::vector<float> gesture_confidence;
  std::vector<bool> correct;
  for (std::size_t i = 0; i < e.samples; ++i) {
    if (e.labels[i] == reject_class) continue;
    gesture_confidence.push_back(e.predicted[i] == reject_class ? -1.0f : e.confidence[i]);
    correct.push_back(e.predicted[i] == e.labels[i]);
  }
  return cnn::reject_sweep(gesture_confidence, correct,
                           cnn::acceptance_confidence(others.confidence, others.predicted, reject_class), thresholds);
}

void print_trade_off_row(std::ostream& out, const cnn::RejectPoint& p) {
  out << "  " << std::fixed << std::setprecision(2) << std::setw(9) << p.threshold << "  " << std::setprecision(4)
      << std::setw(12) << p.false_reject << "  " << std::setw(12) << p.false_accept << "  " << std::setw(6)
      << p.error << "\n";
}

// A model evaluated on the data the flags name: afeis eval's code path, which
// afeis keymap check --model shares (measure_confusion).
struct EvalRun {
  std::string model_path;
  cnn::Model model;
  LoadedData data;
  cnn::Evaluation evaluation;
};
Result<EvalRun> evaluate_model(const std::string& model_path, const DataFlags& d, int threads) {
  auto model = cnn::load_model(model_path);
  if (!model.ok()) return model.error();
  // A model with a reject class has one more class than the gestures: the
  // data is read under its names; answering it counts as an error.
  std::vector<std::string> gestures = model->class_names;
  if (cnn::reject_class_of(gestures) >= 0) gestures.pop_back();
  auto loaded = load_data(d, &gestures, threads);
  if (!loaded.ok()) return loaded.error();
  if (loaded->samples.class_names() != gestures) {
    return Error{"the data's classes are not the model's (" + model_path + ")"};
  }
  const cnn::RenamedDataset as_model(loaded->samples, model->class_names);
  auto e = cnn::evaluate(model->network, as_model, threads);
  if (!e.ok()) return e.error();
  return EvalRun{model_path, std::move(model.value()), std::move(loaded.value()), std::move(e.value())};
}

Flags data_flag_set(Flags flags, const char* default_seed, const char* default_per_class) {
  flags.value("data", "DIR|synthetic", "DIR/<class>/*.png images, or the synthetic diver (required)")
      .value("per-class", "N", "synthetic frames per gesture", default_per_class)
      .value("seed", "S", "synthetic draws", default_seed)
      .value("segmentation", "YAML", "the segmentation configuration (afeis calibrate writes one)")
      .value("threads", "N", "threads; 0: every core", "0")
      .toggle("mirror", "mirror every image left-right and swap the names a mirror changes: left-hand data "
                        "(docs/recognition.md, \"The left hand\")");
  return flags;
}

}  // namespace

int run_train(const std::vector<std::string>& args) {
  Flags flags = data_flag_set(
      Flags("afeis train", "--data DIR|synthetic --out MODEL [--epochs N] [--seed S] [--per-class N]\n"
            "       [--init MODEL [--freeze none|conv] [--synthetic-mix R]]",
            "Trains the gesture CNN (docs/recognition.md) on the synthetic diver or on a folder\n"
            "of camera frames or silhouettes, holding out a validation share; chooses the\n"
            "unknown-input threshold on held-out and non-gesture silhouettes; writes the model,\n"
            "the loss and accuracy curves and the confusion matrix."),
      kTrainSeed, "1200");
  flags.value("out", "MODEL", "the model file to write (required)")
      .value("hand", "right|left", "the hand the model is for, recorded in it (default: left with --mirror, else right)")
      .value("epochs", "N", "passes over the training set (with --init: 15, and at least 200 steps)", "30")
      .value("batch", "N", "mini-batch size", "64")
      .value("lr", "X", "peak learning rate (AdamW, cosine schedule; with --init: 0.001)", "0.003")
      .value("validation", "X", "held-out share of the data", "0.1")
      .value("max-false-reject", "X", "the unknown threshold rejects at most this share of held-out gestures", "0.01")
      .value("reject", "N", "non-gesture silhouettes trained as one more class, 'unknown' (0: no reject class)", "0")
      .value("init", "MODEL", "fine-tune: start from MODEL's weights (a new set of gestures replaces its last layer)")
      .value("freeze", "none|conv", "with --init: 'conv' keeps the convolutions' weights as they are", "none")
      .value("synthetic-mix", "R", "with --init: add synthetic frames of the model's gestures, R x the images of --data", "0")
      .value("channels", "C1,C2,D", "widths of the two convolutions and the hidden dense layer (default: the architecture of docs/recognition.md)")
      .value("curves", "PNG", "loss and accuracy curves (default: MODEL.curves.png)")
      .value("confusion", "PNG", "validation confusion matrix (default: MODEL.confusion.png)");
  switch (flags.parse(args)) {
    case Flags::Outcome::kHelp: return kExitOk;
    case Flags::Outcome::kError: return kExitUsage;
    case Flags::Outcome::kRun: break;
  }
  auto d = data_flags(flags);
  if (!d.ok()) return flags.usage_error(d.error().message);
  if (!flags.has("out")) return flags.usage_error("missing --out MODEL");
  const std::string out = *flags.get("out");
  const std::string hand = flags.get("hand").value_or(d->mirror ? "left" : "right");
  if (hand != "right" && hand != "left") return flags.usage_error("--hand must be right or left, got '" + hand + "'");
  if (d->mirror && hand != "left") return flags.usage_error("--mirror makes a left-hand model (--hand left)");
  cnn::TrainOptions opt;
  int reject_samples = 0;
  for (auto [name, field, lo, hi] : {std::tuple{"epochs", &opt.epochs, 1, 100000}, std::tuple{"batch", &opt.batch_size, 1, 4096},
                                     std::tuple{"threads", &opt.threads, 0, 256},
                                     std::tuple{"reject", &reject_samples, 0, 10000000}}) {
    auto v = flags.get_int(name, lo, hi);
    if (!v.ok()) return flags.usage_error(v.error().message);
    *field = static_cast<int>(*v);
  }
  auto lr = flags.get_double("lr", 1e-6, 1.0);
  auto val = flags.get_double("validation", 0.0, 0.9);
  auto fr = flags.get_double("max-false-reject", 0.0, 1.0);
  for (const auto* r : {&lr, &val, &fr}) {
    if (!r->ok()) return flags.usage_error(r->error().message);
  }
  opt.learning_rate = static_cast<float>(*lr);
  opt.validation_fraction = static_cast<float>(*val);
  opt.seed = d->seed;
  std::optional<std::tuple<int, int, int>> channels;
  if (flags.has("channels")) {
    int c1 = 0, c2 = 0, dense = 0;
    char comma1 = 0, comma2 = 0;
    std::istringstream in(*flags.get("channels"));
    if (!(in >> c1 >> comma1 >> c2 >> comma2 >> dense) || comma1 != ',' || comma2 != ',' || c1 < 1 || c2 < 1 ||
        dense < 1 || !(in >> std::ws).eof()) {
      return flags.usage_error("--channels must be C1,C2,D (whole numbers > 0), got '" + *flags.get("channels") + "'");
    }
    channels.emplace(c1, c2, dense);
  }
  // Every output before the first frame is rendered: an unusable path is
  // found now, not after the training.
  const std::string curves = flags.get("curves").value_or(out + ".curves.png");
  const std::string confusion = flags.get("confusion").value_or(out + ".confusion.png");
  if (Status s = check_output_file(out); !s.ok()) return flags.usage_error("--out " + s.message());
  if (Status s = check_image_output(curves); !s.ok()) return flags.usage_error("--curves " + s.message());
  if (Status s = check_image_output(confusion); !s.ok()) return flags.usage_error("--confusion " + s.message());

  // Fine-tuning (--init): the model's weights; the data's classes decide
  // whether its last layer is kept (the model's gestures, or some of them)
  // or replaced (another set of gestures).
  std::optional<cnn::Model> init;
  std::vector<std::string> init_gestures;  // the init model's classes less its reject class
  bool new_vocabulary = false;
  if (flags.has("init")) {
    if (channels) return flags.usage_error("--channels and --init: the init model fixes the widths");
    auto m = cnn::load_model(*flags.get("init"));
    if (!m.ok()) {
      std::cerr << "afeis train: --init " << m.error().message << "\n";
      return kExitFailed;
    }
    init.emplace(std::move(m.value()));
    init_gestures = init->class_names;
    if (cnn::reject_class_of(init_gestures) >= 0) init_gestures.pop_back();
    if (d->data != "synthetic") {
      auto folder = rec::FolderDataset::open(d->data, d->segmentation, nullptr);
      if (!folder.ok()) {
        std::cerr << "afeis train: " << folder.error().message << "\n";
        return kExitFailed;
      }
      for (const std::string& c : folder.value()->class_names()) {
        if (std::find(init_gestures.begin(), init_gestures.end(), c) == init_gestures.end()) new_vocabulary = true;
      }
    }
    if (!flags.has("epochs")) opt.epochs = kInitEpochs;
    if (!flags.has("lr")) opt.learning_rate = kInitLearningRate;
    if (!flags.has("reject") && cnn::reject_class_of(init->class_names) >= 0) reject_samples = -1;  // one class's worth
  } else if (flags.has("freeze") || flags.has("synthetic-mix")) {
    return flags.usage_error("--freeze and --synthetic-mix fine-tune a model: give --init MODEL");
  }
  const std::string freeze = *flags.get("freeze");
  if (freeze != "none" && freeze != "conv") return flags.usage_error("--freeze must be 'none' or 'conv', got '" + freeze + "'");
  auto mix = flags.get_double("synthetic-mix", 0.0, 100.0);
  if (!mix.ok()) return flags.usage_error(mix.error().message);
  if (*mix > 0.0 && new_vocabulary) {
    return flags.usage_error("--synthetic-mix keeps the model's gestures; " + d->data +
                             " has gestures the model does not know (a new vocabulary)");
  }

  // With --init and the model's gestures, the folder is read under the
  // model's names (a folder per collected gesture, any subset).
  auto loaded = load_data(d.value(), init && !new_vocabulary ? &init_gestures : nullptr, opt.threads);
  if (!loaded.ok()) {
    std::cerr << "afeis train: " << loaded.error().message << "\n";
    return kExitFailed;
  }
  cnn::InMemoryDataset* data = &loaded->samples;
  if (init && !new_vocabulary && data->class_names() != init_gestures) {
    std::cerr << "afeis train: the data's gestures are not the init model's (" << *flags.get("init") << ")\n";
    return kExitFailed;
  }
  // --synthetic-mix R: round(R x the collected images) synthetic-diver frames,
  // the same number for each of the model's gestures (rounded up), rendered
  // with the default scene and segmentation (the shipped model's diver) from
  // their own seed.
  std::optional<cnn::InMemoryDataset> synthetic;
  if (*mix > 0.0) {
    const auto wanted = static_cast<long long>(std::llround(*mix * static_cast<double>(data->size())));
    const int per_gesture = static_cast<int>(std::max<long long>(
        1, (wanted + static_cast<long long>(init_gestures.size()) - 1) / static_cast<long long>(init_gestures.size())));
    const rec::SyntheticDataset frames(synth::SynthConfig{}, segment::SegmentConfig{}, per_gesture, d->seed + 53);
    if (frames.class_names() != init_gestures) {
      std::cerr << "afeis train: --synthetic-mix: the init model's gestures are not the synthetic diver's\n";
      return kExitFailed;
    }
    std::cerr << "  + " << frames.size() << " synthetic frames (" << per_gesture << " per gesture: " << *mix
              << " x " << data->size() << " collected images over " << init_gestures.size() << " gestures)\n";
    auto copy = cnn::InMemoryDataset::copy_of(frames, opt.threads);
    if (!copy.ok()) {
      std::cerr << "afeis train: " << copy.error().message << "\n";
      return kExitFailed;
    }
    synthetic.emplace(std::move(copy.value()));
  }
  // With a reject class: the gestures under one more class name, joined to
  // non-gesture silhouettes labelled with it (drawn from their own seed).
  // Fine-tuning a model with a reject class keeps one: by default as many
  // non-gestures as the mean images per gesture class.
  std::vector<std::string> names = data->class_names();
  const std::size_t gestures = names.size();
  const std::size_t gesture_samples = data->size() + (synthetic ? synthetic->size() : 0);
  if (reject_samples < 0) {
    std::size_t present = 0;  // classes with at least one image
    std::vector<bool> seen(gestures, false);
    for (std::size_t i = 0; i < data->size(); ++i) {
      int label = 0;
      std::vector<std::uint8_t> px(static_cast<std::size_t>(data->shape().size()));
      if (data->get(i, px.data(), &label).ok() && !seen[static_cast<std::size_t>(label)]) {
        seen[static_cast<std::size_t>(label)] = true;
        ++present;
      }
    }
    const std::size_t classes = synthetic ? gestures : std::max<std::size_t>(1, present);
    reject_samples = static_cast<int>(std::max<std::size_t>(1, (gesture_samples + classes / 2) / classes));
  }
  std::optional<cnn::InMemoryDataset> joined;
  if (reject_samples > 0 || synthetic) {
    if (reject_samples > 0) names.push_back(cnn::kRejectClassName);
    const cnn::RenamedDataset renamed(*data, names);
    std::vector<const cnn::Dataset*> parts{&renamed};
    std::optional<cnn::RenamedDataset> renamed_synthetic;
    if (synthetic) parts.push_back(&renamed_synthetic.emplace(*synthetic, names));
    const cnn::NonGestureDataset others(data->shape(), static_cast<std::size_t>(reject_samples), d->seed + 31,
                                        names, static_cast<int>(gestures));
    if (reject_samples > 0) parts.push_back(&others);
    auto both = cnn::ConcatDataset::create(parts);
    if (!both.ok()) {
      std::cerr << "afeis train: " << both.error().message << "\n";
      return kExitFailed;
    }
    auto copy = cnn::InMemoryDataset::copy_of(both.value(), opt.threads);
    if (!copy.ok()) {
      std::cerr << "afeis train: " << copy.error().message << "\n";
      return kExitFailed;
    }
    joined.emplace(std::move(copy.value()));
    if (reject_samples > 0)
      std::cerr << "  + " << reject_samples << " non-gesture silhouettes as class '" << cnn::kRejectClassName << "'\n";
  }
  const cnn::Dataset& train_data = joined ? static_cast<const cnn::Dataset&>(*joined) : *data;
  if (init && !flags.has("epochs")) {
    // Few images make few batches: at least kInitMinSteps optimizer steps.
    const auto held = static_cast<std::size_t>(std::floor(static_cast<double>(train_data.size()) * opt.validation_fraction));
    const std::size_t batches = std::max<std::size_t>(
        1, (train_data.size() - held + static_cast<std::size_t>(opt.batch_size) - 1) / static_cast<std::size_t>(opt.batch_size));
    opt.epochs = std::max(opt.epochs, static_cast<int>((kInitMinSteps + batches - 1) / batches));
    std::cerr << "  " << opt.epochs << " epochs of " << batches << " batches (--init: " << kInitEpochs
              << " epochs, at least " << kInitMinSteps << " steps)\n";
  }
  if (init && !new_vocabulary && names != init->class_names) {
    std::cerr << "afeis train: " << names.size() << " classes (--reject adds '" << cnn::kRejectClassName
              << "', --reject 0 drops it) where the init model " << *flags.get("init") << " has "
              << init->class_names.size() << "\n";
    return kExitFailed;
  }
  cnn::Architecture arch = cnn::default_architecture(static_cast<int>(names.size()));
  if (init) arch = init->network.architecture();
  if (channels) {
    const auto [c1, c2, dense] = *channels;
    // The same layers as the default, other widths.
    int seen = 0;
    for (cnn::LayerSpec& l : arch.layers) {
      if (l.kind == cnn::LayerKind::kConv) l.outputs = seen++ == 0 ? c1 : c2;
    }
    for (std::size_t i = 0; i + 2 < arch.layers.size(); ++i) {
      if (arch.layers[i].kind == cnn::LayerKind::kDense) {
        arch.layers[i].outputs = dense;
        break;
      }
    }
  }
  Result<cnn::Network> net = Error{"no network"};
  if (!init) {
    net = cnn::Network::create(arch);
    if (net.ok()) net->init(d->seed);
  } else if (new_vocabulary) {
    net = cnn::replace_last_layer(init->network, static_cast<int>(names.size()), d->seed);
    if (net.ok()) std::cerr << "fine-tuning " << *flags.get("init") << " to " << names.size()
                            << " new classes: the last layer replaced, the rest kept\n";
  } else {
    net = init->network;
    std::cerr << "fine-tuning " << *flags.get("init") << " on its own " << names.size() << " classes\n";
  }
  if (!net.ok()) {
    std::cerr << "afeis train: " << net.error().message << "\n";
    return kExitFailed;
  }
  if (freeze == "conv") opt.frozen_layers = cnn::conv_prefix_layers(net->architecture());
  std::cerr << cnn::describe(net->architecture());
  Progress bar("train");
  opt.on_progress = [&bar](const cnn::TrainProgress& p) {
    std::ostringstream t;
    t << "epoch " << p.epoch + 1 << "/" << p.epochs << "  loss " << std::fixed << std::setprecision(3) << p.loss
      << "  acc " << std::setprecision(1) << 100.0 * p.accuracy << "%  left " << duration(p.remaining_s);
    bar.show(static_cast<double>(p.batch + 1) / p.batches, t.str());
  };
  opt.on_epoch = [&bar](const cnn::EpochStats& e) {
    std::ostringstream t;
    t << "epoch " << e.epoch + 1 << "  loss " << std::fixed << std::setprecision(4) << e.train_loss << "  acc "
      << std::setprecision(2) << 100.0 * e.train_accuracy << "%  val loss " << std::setprecision(4) << e.val_loss
      << "  val acc " << std::setprecision(2) << 100.0 * e.val_accuracy << "%  " << duration(e.seconds);
    bar.show(1.0, t.str(), true);
  };
  auto history = cnn::train(&net.value(), train_data, opt);
  if (!history.ok()) {
    std::cerr << "afeis train: " << history.error().message << "\n";
    return kExitFailed;
  }
  std::cerr << "trained " << history->train_samples << " samples in " << duration(history->seconds) << "\n";

  // The unknown answer: the highest threshold that rejects at most the
  // allowed share of held-out gestures; the false-accept rate of
  // non-gesture silhouettes at that threshold is reported.
  // With a reject class its answers count as rejected at every threshold;
  // the held-out non-gestures of the validation split are left out of the
  // gestures, and fresh ones (another seed than training's) measure false accepts.
  cnn::Model model{net.value(), names, 0.0f, hand == "left" ? cnn::Hand::kLeft : cnn::Hand::kRight};
  const int reject_class = cnn::reject_class_of(names);
  const cnn::Evaluation& v = history->validation;
  if (v.samples > 0) {
    cnn::NonGestureDataset others(net->input_shape(), 2000, d->seed + 77, names, 0);
    auto oe = cnn::evaluate(net.value(), others, opt.threads);
    if (oe.ok()) {
      std::vector<float> thresholds;
      for (int i = 0; i <= 100; ++i) thresholds.push_back(static_cast<float>(i) / 100.0f);
      const auto sweep = trade_off(v, oe.value(), reject_class, thresholds);
      std::cerr << "unknown-input trade-off on held-out gestures and " << oe->samples
                << " non-gesture silhouettes:\n  threshold  false-reject  false-accept   error\n";
      for (const cnn::RejectPoint& p : sweep) {
        if (p.false_reject <= *fr) model.reject_threshold = p.threshold;  // thresholds ascend
        if (static_cast<int>(std::lround(p.threshold * 100)) % 10 == 0) print_trade_off_row(std::cerr, p);
      }
      std::cerr << "unknown threshold " << model.reject_threshold << " (at most " << *fr
                << " of held-out gestures rejected)\n";
    }
  }
  Status saved = cnn::save_model(model, out);
  if (!saved.ok()) {
    std::cerr << "afeis train: " << saved.message() << "\n";
    return kExitFailed;
  }
  // The model is written; a figure that cannot be still fails the run.
  bool figures = true;
  if (Status s = write_image(curves, draw_curves(history.value())); !s.ok()) {
    std::cerr << "afeis train: " << s.message() << "\n";
    figures = false;
  }
  if (v.samples > 0) {
    if (Status s = write_image(confusion, draw_confusion(v, names)); !s.ok()) {
      std::cerr << "afeis train: " << s.message() << "\n";
      figures = false;
    }
  }
  if (!figures) {
    std::cerr << "afeis train: the model is in " << out << "\n";
    return kExitFailed;
  }
  std::cout << "wrote " << out << ", " << curves << (v.samples > 0 ? ", " + confusion : "") << "\n";
  if (v.samples > 0) print_evaluation(v, names);
  return kExitOk;
}

int run_eval(const std::vector<std::string>& args) {
  Flags flags = data_flag_set(
      Flags("afeis eval",
            "[--model MODEL] --data DIR|synthetic [--seed S] [--per-class N] [--confusion PNG]\n"
            "       [--keymaps DIR [--confusion-threshold PCT]]",
            "Evaluates a model on synthetic frames (by default from a seed that training does\n"
            "not use) or on a folder of images. Prints accuracy, per-class error, the worst\n"
            "confusions, a table of every gesture and the most confused pairs; with --keymaps,\n"
            "a warning for each pair the model confuses more than the threshold that a keymap\n"
            "of DIR gives different meanings in one slot (docs/recognition.md, \"Checking a\n"
            "model before the dive\"). The last line is one JSON object\n"
            "{\"per_class\":[..],\"confused\":[..],\"accuracy\":..,\"classes\":..,\"samples\":..}."),
      kEvalSeed, "100");
  flags.value("model", "MODEL", "the model file (default: the shipped model)")
      .value("non-gestures", "N", "also N non-gesture silhouettes: prints the unknown-input trade-off", "0")
      .value("errors", "DIR", "writes each wrongly classified sample (network input, and its frame) into DIR")
      .value("confusion", "PNG", "writes the confusion matrix as a picture (as afeis train's)")
      .value("keymaps", "DIR", "warns about confused pairs that the keymap set in DIR gives different meanings")
      .value("confusion-threshold", "PCT", "with --keymaps: warn above this share of a pair's samples [%]",
             kConfusionThreshold);
  switch (flags.parse(args)) {
    case Flags::Outcome::kHelp: return kExitOk;
    case Flags::Outcome::kError: return kExitUsage;
    case Flags::Outcome::kRun: break;
  }
  auto d = data_flags(flags);
  if (!d.ok()) return flags.usage_error(d.error().message);
  auto threads = flags.get_int("threads", 0, 256);
  if (!threads.ok()) return flags.usage_error(threads.error().message);
  auto non_gestures = flags.get_int("non-gestures", 0, 10000000);
  if (!non_gestures.ok()) return flags.usage_error(non_gestures.error().message);
  auto threshold = confusion_threshold(flags);
  if (!threshold.ok()) return flags.usage_error(threshold.error().message);
  // Before the frames are rendered and the model run: --errors and
  // --confusion are usable, the keymap set is sound.
  if (flags.has("errors")) {
    if (Status s = check_output_dir(*flags.get("errors")); !s.ok()) return flags.usage_error("--errors " + s.message());
  }
  if (flags.has("confusion")) {
    if (Status s = check_image_output(*flags.get("confusion")); !s.ok()) {
      return flags.usage_error("--confusion " + s.message());
    }
  }
  std::optional<interpreter::KeymapSet> keymaps;
  if (flags.has("keymaps")) {
    auto set = interpreter::load_keymap_set(*flags.get("keymaps"));
    if (!set.ok()) return flags.usage_error("--keymaps " + set.error().message);
    keymaps.emplace(std::move(set.value()));
  }
  auto run = evaluate_model(flags.get("model").value_or(rec::default_model_path()), d.value(),
                            static_cast<int>(*threads));
  if (!run.ok()) {
    std::cerr << "afeis eval: " << run.error().message << "\n";
    return kExitFailed;
  }
  const cnn::Model* model = &run->model;
  const cnn::Evaluation& e = run->evaluation;
  std::cout << "model " << run->model_path << " (" << cnn::hand_name(model->hand) << " hand)\n";
  if ((model->hand == cnn::Hand::kLeft) != d->mirror) {
    std::cerr << "afeis eval: warning: a " << cnn::hand_name(model->hand) << "-hand model on "
              << (d->mirror ? "mirrored (left-hand)" : "right-hand") << " data\n";
  }
  if (*non_gestures > 0) {
    const cnn::NonGestureDataset others(model->network.input_shape(), static_cast<std::size_t>(*non_gestures),
                                        d->seed + 77, model->class_names, 0);
    auto oe = cnn::evaluate(model->network, others, static_cast<int>(*threads));
    if (!oe.ok()) {
      std::cerr << "afeis eval: " << oe.error().message << "\n";
      return kExitFailed;
    }
    std::vector<float> thresholds{0.0f, 0.5f, 0.7f, 0.8f, 0.9f, 0.95f, 0.99f};
    thresholds.push_back(model->reject_threshold);
    std::sort(thresholds.begin(), thresholds.end());
    thresholds.erase(std::unique(thresholds.begin(), thresholds.end()), thresholds.end());
    std::cout << "unknown-input trade-off on " << e.samples << " gestures and " << oe->samples
              << " non-gesture silhouettes (model threshold " << model->reject_threshold
              << "):\n  threshold  false-reject  false-accept   error\n";
    for (const cnn::RejectPoint& p : trade_off(e, oe.value(), cnn::reject_class_of(model->class_names), thresholds))
      print_trade_off_row(std::cout, p);
  }
  if (flags.has("errors")) {
    auto n = write_errors(e, run->data, model->class_names, *flags.get("errors"));
    if (!n.ok()) {
      std::cerr << "afeis eval: " << n.error().message << "\n";
      return kExitFailed;
    }
    std::cout << n.value() << " wrongly classified samples written to " << *flags.get("errors") << "\n";
  }
  if (flags.has("confusion")) {
    if (Status s = write_image(*flags.get("confusion"), draw_confusion(e, model->class_names)); !s.ok()) {
      std::cerr << "afeis eval: " << s.message() << "\n";
      return kExitFailed;
    }
    std::cout << "confusion matrix written to " << *flags.get("confusion") << "\n";
  }
  print_summary(e, model->class_names);
  const interpreter::ConfusionMatrix matrix = confusion_matrix(e, model->class_names);
  std::string json = print_per_gesture(matrix);
  if (keymaps) {
    const std::size_t n =
        print_conflicts(std::cout, matrix, *threshold, interpreter::keymap_conflicts(matrix, *keymaps, *threshold));
    std::cout << *flags.get("keymaps") << ": " << n << (n == 1 ? " pair" : " pairs") << " confused more than "
              << interpreter::percent(*threshold) << " of the time with different meanings in one slot\n";
    json += "\"conflicts\":" + std::to_string(n) + ",";
  }
  print_json(e, model->class_names, json);  // the last line
  return kExitOk;
}

Result<ModelConfusion> measure_confusion(const std::string& model_path, const std::string& data, int per_class,
                                         std::uint64_t seed, int threads) {
  DataFlags d;
  d.data = data;
  d.per_class = per_class;
  d.seed = seed;
  auto run = evaluate_model(model_path, d, threads);
  if (!run.ok()) return run.error();
  return ModelConfusion{model_path, run->evaluation.accuracy, run->evaluation.samples,
                        confusion_matrix(run->evaluation, run->model.class_names)};
}

}  // namespace afeis::app
