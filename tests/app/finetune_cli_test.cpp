// afeis train --init as a user runs it: the shipped model adapts to another
// team's glove (rendered by the synthetic diver, segmented with a calibration
// that afeis calibrate makes) in a few epochs, and a new set of gestures
// replaces its last layer while the convolutions stay as they were.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "afeis/cnn/model_file.hpp"
#include "run_afeis.hpp"
#include "temp_dir.hpp"

namespace {

namespace fs = std::filesystem;
using afeis::testing::Outcome;
using afeis::testing::run_afeis;
using afeis::testing::TempDir;

double last_accuracy(const std::string& out) {
  const auto at = out.rfind("\"accuracy\":");
  if (at == std::string::npos) return -1.0;
  return std::stod(out.substr(at + 11));
}

// The glove's box of `file` in DIR/labels.csv, as x,y,w,h.
std::string box_of(const std::string& dir, const std::string& file) {
  std::ifstream in(dir + "/labels.csv");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(file + ",", 0) != 0) continue;
    std::stringstream s(line.substr(file.size() + 1));
    std::string x, y, w, h;
    std::getline(s, x, ',');
    std::getline(s, y, ',');
    std::getline(s, w, ',');
    std::getline(s, h, ',');
    return x + "," + y + "," + w + "," + h;
  }
  return "";
}

// The first configuration of `views` with the union of their glove colour
// ranges (none of them wraps through hue 0 here), written to `out`.
void write_union(const std::vector<std::string>& views, const std::string& out) {
  const std::vector<std::string> keys{"h_low", "h_high", "s_low", "s_high", "v_low", "v_high"};
  std::vector<int> value(keys.size(), -1);
  std::vector<std::string> first;
  for (std::size_t f = 0; f < views.size(); ++f) {
    std::ifstream in(views[f]);
    for (std::string line; std::getline(in, line);) {
      if (f == 0) first.push_back(line);
      for (std::size_t k = 0; k < keys.size(); ++k) {
        if (line.rfind("  " + keys[k] + ":", 0) != 0) continue;
        const int v = std::stoi(line.substr(keys[k].size() + 3));
        const bool low = k % 2 == 0;
        if (value[k] < 0 || (low ? v < value[k] : v > value[k])) value[k] = v;
      }
    }
  }
  std::ofstream o(out);
  for (const std::string& line : first) {
    std::string l = line;
    for (std::size_t k = 0; k < keys.size(); ++k) {
      if (line.rfind("  " + keys[k] + ":", 0) == 0) l = "  " + keys[k] + ": " + std::to_string(value[k]);
    }
    o << l << "\n";
  }
}

TEST(FinetuneCliTest, ShippedModelAdaptsToAnotherGloveInFewEpochs) {
  const TempDir dir("finetune_glove");
  // The other team's diver of tools/finetune_table.sh: a magenta mitten-thick
  // glove, larger hands, a wider lens.
  const std::string scene =
      " --glove-hue 330 --hand-scale 1.15 --finger-scale 0.7 --girth-scale 1.6 --camera-fov 75"
      " --format jpg --threads 1";
  const std::string train = dir.file("train"), test = dir.file("test");
  Outcome a = run_afeis("synth dataset --out " + train + " --per-class 6 --seed 21" + scene);
  ASSERT_EQ(a.code, 0) << a.out;
  Outcome b = run_afeis("synth dataset --out " + test + " --per-class 4 --seed 22" + scene);
  ASSERT_EQ(b.code, 0) << b.out;
  // The calibration of tools/finetune_table.sh: afeis calibrate on the glove
  // in 5 frames, the union of their colour ranges.
  const std::string glove = dir.file("glove.yaml");
  std::vector<std::string> views;
  for (const char* file : {"A/000000.jpg", "E/000000.jpg", "fist/000000.jpg", "palm/000000.jpg", "hook/000000.jpg"}) {
    const std::string roi = box_of(train, file);
    ASSERT_FALSE(roi.empty()) << file;
    views.push_back(dir.file("glove_" + std::to_string(views.size()) + ".yaml"));
    Outcome c = run_afeis("calibrate --image " + train + "/" + file + " --roi " + roi + " --out " + views.back());
    ASSERT_EQ(c.code, 0) << c.out;
  }
  write_union(views, glove);
  Outcome before = run_afeis("eval --data " + test + " --segmentation " + glove + " --threads 1");
  ASSERT_EQ(before.code, 0) << before.out;
  const std::string model = dir.file("team.afm");
  // 5 epochs of 5 batches: 25 optimizer steps on 6 frames a gesture.
  Outcome t = run_afeis("train --init models/gestures.afm --data " + train + " --segmentation " + glove +
                        " --epochs 5 --threads 1 --out " + model);
  ASSERT_EQ(t.code, 0) << t.out;
  EXPECT_NE(t.out.find("fine-tuning models/gestures.afm on its own 51 classes"), std::string::npos) << t.out;
  Outcome after = run_afeis("eval --model " + model + " --data " + test + " --segmentation " + glove + " --threads 1");
  ASSERT_EQ(after.code, 0) << after.out;
  const double x = last_accuracy(before.out), y = last_accuracy(after.out);
  // Measured: 0.795 before, 0.86 after (200 test frames; 0.855 after 10
  // epochs): the shipped model misreads the thick glove's silhouettes, a few
  // images a gesture teach it.
  EXPECT_LT(x, 0.84) << before.out;
  EXPECT_GE(y, 0.82) << after.out;
  EXPECT_GE(y, x + 0.03) << "before " << x << ", after " << y;
  std::cout << "changed glove: " << x << " before, " << y << " after fine-tuning\n";
  // The class names, the reject class and a threshold chosen again.
  auto m = afeis::cnn::load_model(model);
  ASSERT_TRUE(m.ok()) << m.error().message;
  auto shipped = afeis::cnn::load_model("models/gestures.afm");
  ASSERT_TRUE(shipped.ok()) << shipped.error().message;
  EXPECT_EQ(m->class_names, shipped->class_names);
  EXPECT_GT(m->reject_threshold, 0.0f);
}

// Three shapes as grey silhouettes (the layout afeis collect writes), each
// drawn at a jittered size, place and angle.
void write_shapes(const std::string& dir, int per_class) {
  const std::vector<std::string> names{"bar", "disc", "wedge"};
  for (std::size_t c = 0; c < names.size(); ++c) {
    fs::create_directories(dir + "/" + names[c]);
    for (int k = 0; k < per_class; ++k) {
      cv::Mat1b img(96, 96, static_cast<unsigned char>(0));
      const double angle = -20.0 + 40.0 * k / per_class;
      const cv::Point2f centre(48.0f + static_cast<float>(k % 3) * 3.0f, 48.0f - static_cast<float>(k % 4) * 2.0f);
      const float size = 50.0f + static_cast<float>(k % 5) * 5.0f;
      if (c == 0) {
        cv::Point2f p[4];
        cv::RotatedRect(centre, cv::Size2f(size, size * 0.3f), static_cast<float>(angle)).points(p);
        std::vector<cv::Point> q(p, p + 4);
        cv::fillConvexPoly(img, q, cv::Scalar(255));
      } else if (c == 1) {
        cv::circle(img, centre, static_cast<int>(size / 2), cv::Scalar(255), cv::FILLED);
      } else {
        const double r = size / 2, a = angle * M_PI / 180.0;
        std::vector<cv::Point> q;
        for (int i = 0; i < 3; ++i) {
          const double t = a + i * 2.0 * M_PI / 3.0;
          q.emplace_back(static_cast<int>(centre.x + r * std::cos(t)), static_cast<int>(centre.y + r * std::sin(t)));
        }
        cv::fillConvexPoly(img, q, cv::Scalar(255));
      }
      cv::imwrite(dir + "/" + names[c] + "/" + std::to_string(k) + ".png", img);
    }
  }
}

TEST(FinetuneCliTest, NewGestureSetReplacesTheLastLayer) {
  const TempDir dir("finetune_vocabulary");
  const std::string data = dir.file("shapes");
  write_shapes(data, 20);
  const std::string model = dir.file("shapes.afm");
  Outcome t = run_afeis("train --init models/gestures.afm --freeze conv --data " + data +
                        " --epochs 30 --threads 1 --out " + model);
  ASSERT_EQ(t.code, 0) << t.out;
  EXPECT_NE(t.out.find("to 4 new classes"), std::string::npos) << t.out;  // 3 + unknown
  auto m = afeis::cnn::load_model(model);
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_EQ(m->class_names, (std::vector<std::string>{"bar", "disc", "wedge", "unknown"}));
  auto init = afeis::cnn::load_model("models/gestures.afm");
  ASSERT_TRUE(init.ok()) << init.error().message;
  // Frozen: every layer up to the last convolution keeps the init model's
  // weights; the hidden dense layer learned.
  const int frozen = afeis::cnn::conv_prefix_layers(init->network.architecture());
  ASSERT_GT(frozen, 0);
  const afeis::cnn::ParamRange& last_conv = init->network.ranges()[static_cast<std::size_t>(frozen - 1)];
  const std::size_t conv_end = last_conv.bias_offset + last_conv.bias_count;
  ASSERT_LT(conv_end, m->network.param_count());
  EXPECT_TRUE(std::equal(init->network.params().begin(), init->network.params().begin() + conv_end,
                         m->network.params().begin()));
  EXPECT_FALSE(std::equal(init->network.params().begin() + conv_end,
                          init->network.params().begin() + conv_end + 1000, m->network.params().begin() + conv_end));
  // It loads and tells the shapes apart (chance: a third).
  Outcome e = run_afeis("eval --model " + model + " --data " + data + " --threads 1");
  ASSERT_EQ(e.code, 0) << e.out;
  EXPECT_NE(e.out.find("\"classes\":3,\"samples\":60}"), std::string::npos) << e.out;
  EXPECT_GE(last_accuracy(e.out), 0.8) << e.out;
}

TEST(FinetuneCliTest, FineTuningFlagsNeedInit) {
  const TempDir dir("finetune_flags");
  Outcome o = run_afeis("train --data synthetic --freeze conv --out " + dir.file("m.afm"));
  EXPECT_EQ(o.code, 2) << o.out;
  EXPECT_NE(o.out.find("--init"), std::string::npos) << o.out;
  Outcome bad = run_afeis("train --data synthetic --init " + dir.file("none.afm") + " --out " + dir.file("m.afm"));
  EXPECT_EQ(bad.code, 1) << bad.out;
  EXPECT_NE(bad.out.find(dir.file("none.afm")), std::string::npos) << bad.out;
}

}  // namespace
