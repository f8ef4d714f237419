// The model file: a round trip keeps everything bit for bit, and every kind
// of damage is a clear error naming the file and what is wrong.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>

#include "afeis/cnn/model_file.hpp"
#include "temp_dir.hpp"

namespace afeis::cnn {
namespace {

Model small_model() {
  auto net = Network::create(default_architecture(4));
  net->init(3);
  for (const ParamRange& r : net->ranges())
    for (size_t j = 0; j < r.bias_count; ++j) net->params()[r.bias_offset + j] = 0.01f * static_cast<float>(j);
  return Model{net.value(), {"fist", "open_palm", "V", "thumbs_up"}, 0.75f};
}

// A path in this test program's own temporary directory.
std::string temp_path(const char* name) {
  static const afeis::testing::TempDir dir("cnn_model_file");
  return dir.file(name);
}

std::vector<uint8_t> read_all(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

void write_all(const std::string& path, const std::vector<uint8_t>& b) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

// Rewrites the checksum after an edit, so that the edit itself is what the
// reader meets.
void reseal(std::vector<uint8_t>* b) {
  const uint32_t crc = crc32(b->data(), b->size() - 4);
  for (int i = 0; i < 4; ++i) (*b)[b->size() - 4 + i] = static_cast<uint8_t>(crc >> (8 * i));
}

TEST(Crc32Test, MatchesTheStandardCheckValue) {
  const char* s = "123456789";
  EXPECT_EQ(crc32(reinterpret_cast<const uint8_t*>(s), 9), 0xCBF43926u);
}

TEST(ModelFileTest, RoundTripKeepsEverything) {
  const Model m = small_model();
  const std::string path = temp_path("roundtrip.afm");
  ASSERT_TRUE(save_model(m, path).ok());
  auto back = load_model(path);
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(back->class_names, m.class_names);
  EXPECT_EQ(back->reject_threshold, 0.75f);
  EXPECT_EQ(back->network.input_shape(), m.network.input_shape());
  EXPECT_EQ(back->network.architecture().layers, m.network.architecture().layers);
  ASSERT_EQ(back->network.param_count(), m.network.param_count());
  EXPECT_EQ(std::memcmp(back->network.params().data(), m.network.params().data(),
                        m.network.param_count() * sizeof(float)),
            0);
  // The size on disk: the header, the layers, the names and 4 bytes a weight.
  const auto bytes = read_all(path);
  EXPECT_GT(bytes.size(), 4 * m.network.param_count());
  EXPECT_LT(bytes.size(), 4 * m.network.param_count() + 1024);
  std::remove(path.c_str());
}

TEST(ModelFileTest, TheHandRoundTripsAndARightHandModelIsStillVersionOne) {
  Model left = small_model();
  left.hand = Hand::kLeft;
  const auto bytes = encode_model(left).value();
  EXPECT_EQ(bytes[8], 2);  // the version word: a hand field
  auto back = decode_model(bytes, "left.afm");
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(back->hand, Hand::kLeft);
  EXPECT_EQ(back->class_names, left.class_names);
  EXPECT_EQ(back->reject_threshold, 0.75f);
  EXPECT_EQ(back->network.params(), left.network.params());
  EXPECT_STREQ(hand_name(back->hand), "left");
  // A right-hand model is the version 1 file it always was, 4 bytes shorter.
  const auto right = encode_model(small_model()).value();
  EXPECT_EQ(right[8], 1);
  EXPECT_EQ(right.size() + 4, bytes.size());
  auto r = decode_model(right, "right.afm");
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->hand, Hand::kRight);
  EXPECT_STREQ(hand_name(r->hand), "right");
}

TEST(ModelFileTest, AFileWrittenBeforeTheHandFieldReadsAsRight) {
  // The shipped model was written by a build without the field.
  auto shipped = load_model(std::string(AFEIS_SOURCE_DIR) + "/models/gestures.afm");
  ASSERT_TRUE(shipped.ok()) << shipped.error().message;
  EXPECT_EQ(shipped->hand, Hand::kRight);
  // Written again, it is the same bytes.
  const auto bytes = read_all(std::string(AFEIS_SOURCE_DIR) + "/models/gestures.afm");
  EXPECT_EQ(encode_model(shipped.value()).value(), bytes);
}

TEST(ModelFileTest, AHandOtherThanRightOrLeftIsNamed) {
  Model left = small_model();
  left.hand = Hand::kLeft;
  auto bytes = encode_model(left).value();
  // The hand word follows the reject threshold, 4 + 4 P + 8 bytes before the end.
  const std::size_t at = bytes.size() - 4 - 4 * left.network.param_count() - 8 - 4;
  ASSERT_EQ(bytes[at], 1);
  bytes[at] = 7;
  reseal(&bytes);
  auto m = decode_model(bytes, "models/x.afm");
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.error().message, "models/x.afm: hand 7 (0 right, 1 left)");
}

TEST(ModelFileTest, FlippedByteIsAChecksumMismatch) {
  auto bytes = encode_model(small_model()).value();
  bytes[bytes.size() / 2] ^= 0x10;  // inside the weights
  auto m = decode_model(bytes, "models/x.afm");
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.error().message.rfind("models/x.afm: checksum mismatch (stored 0x", 0), 0u)
      << m.error().message;
}

TEST(ModelFileTest, TruncatedFileSaysWhereAndHowLong) {
  const Model model = small_model();
  const auto bytes = encode_model(model).value();
  const std::string path = temp_path("truncated.afm");
  write_all(path, std::vector<uint8_t>(bytes.begin(), bytes.begin() + 1234));
  auto m = load_model(path);
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.error().message,
            path + ": truncated at byte 1234 (expected " + std::to_string(bytes.size()) + ")");
  // Cut inside the header: the size is not known yet.
  auto tiny = decode_model(std::vector<uint8_t>(bytes.begin(), bytes.begin() + 10), "m.afm");
  ASSERT_FALSE(tiny.ok());
  EXPECT_EQ(tiny.error().message, "m.afm: truncated at byte 10 (expected at least 24)");
  std::remove(path.c_str());
}

TEST(ModelFileTest, WrongMagicIsNotAModel) {
  auto bytes = encode_model(small_model()).value();
  bytes[0] = 'P';
  auto m = decode_model(bytes, "models/x.afm");
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.error().message, "models/x.afm: not an AFEIS model file (bad magic)");
  auto empty = decode_model({}, "models/empty.afm");
  ASSERT_FALSE(empty.ok());
  EXPECT_EQ(empty.error().message, "models/empty.afm: empty file (expected an AFEIS model)");
}

TEST(ModelFileTest, OtherVersionIsNamed) {
  auto bytes = encode_model(small_model()).value();
  bytes[8] = 3;  // the version word, little-endian
  reseal(&bytes);
  auto m = decode_model(bytes, "models/x.afm");
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.error().message, "models/x.afm: format version 3, this build reads 1 and 2");
}

TEST(ModelFileTest, ExtraBytesAreAnError) {
  auto bytes = encode_model(small_model()).value();
  const size_t size = bytes.size();
  bytes.push_back(0);
  auto m = decode_model(bytes, "x.afm");
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.error().message,
            "x.afm: 1 extra bytes after the end of the model (expected " + std::to_string(size) + " bytes)");
}

// Layout offsets of the body (see model_file.hpp): 20 header bytes, 12 for
// the input shape, 4 for the layer count, then 32 bytes a layer.
constexpr size_t kFirstLayer = 36;
constexpr size_t kLayerBytes = 32;

TEST(ModelFileTest, ArchitectureThatContradictsItsShapesIsAMismatch) {
  auto bytes = encode_model(small_model()).value();
  // Layer 0 (conv 8 5x5 /2 pad 2): declare 6 filters instead of 8. The weights
  // no longer fit and the declared output shape (8, 32, 32) is wrong.
  bytes[kFirstLayer + 4] = 6;
  reseal(&bytes);
  auto m = decode_model(bytes, "models/x.afm");
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.error().message,
            "models/x.afm: layer 0 (conv) declares output (8, 32, 32), its shape is (6, 32, 32)");
}

TEST(ModelFileTest, WeightCountThatDoesNotFitIsAMismatch) {
  const Model model = small_model();
  auto bytes = encode_model(model).value();
  // The parameter count sits just before the weights.
  const size_t count_at = bytes.size() - 4 - 4 * model.network.param_count() - 8;
  bytes[count_at] = static_cast<uint8_t>(bytes[count_at] - 1);
  reseal(&bytes);
  auto m = decode_model(bytes, "models/x.afm");
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.error().message, "models/x.afm: weights: " + std::to_string(model.network.param_count() - 1) +
                                   " values, the architecture needs " +
                                   std::to_string(model.network.param_count()));
}

TEST(ModelFileTest, UnknownLayerKindIsNamed) {
  auto bytes = encode_model(small_model()).value();
  bytes[kFirstLayer + 2 * kLayerBytes] = 42;  // layer 2's kind
  reseal(&bytes);
  auto m = decode_model(bytes, "models/x.afm");
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.error().message, "models/x.afm: layer 2: unknown layer kind 42");
}

TEST(ModelFileTest, ClassNamesMustMatchTheOutputs) {
  Model m = small_model();
  m.class_names.pop_back();
  auto bytes = encode_model(m);
  ASSERT_FALSE(bytes.ok());
  EXPECT_EQ(bytes.error().message, "3 class names for a network of 4 outputs");
  EXPECT_FALSE(save_model(m, temp_path("never.afm")).ok());
}

TEST(ModelFileTest, MissingFileIsNamed) {
  auto m = load_model("/nonexistent/dir/model.afm");
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.error().message.rfind("/nonexistent/dir/model.afm: cannot open", 0), 0u);
}

// A directory where the model should be: an error naming it, not the
// exception an ifstream throws when it reads one.
TEST(ModelFileTest, ADirectoryIsNamedNotThrown) {
  const afeis::testing::TempDir dir("cnn_model_file");
  auto m = load_model(dir.path());
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.error().message, dir.path() + ": is a directory, not a file");
}

}  // namespace
}  // namespace afeis::cnn
