// idl_schema: the omgidl schema text of one type out of idl/afeis.idl: the
// struct, what it depends on (first), nothing else, inside its modules.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

#include "afeis/recording/idl_schema.hpp"

namespace afeis::recording {
namespace {

std::string project_idl() {
  std::ifstream in(std::string(AFEIS_SOURCE_DIR) + "/idl/afeis.idl");
  return {std::istreambuf_iterator<char>(in), {}};
}

TEST(IdlSchemaTest, TakesTheStructAndWhatItDependsOnInOrder) {
  const std::string idl = R"(// header
module a {
module b {

struct Unused { long u; };

// A box.
// Two lines of comment.
struct Box {
  long x;  // [px]
};

enum Mode { M_ONE, M_TWO };

struct Inner { Box box; /* a { brace } in a comment */ };

// The root.
struct Root {
  @key string<8> id;
  sequence<Inner, 4> inners;
  Mode mode;
};

};  // module b
};  // module a
)";
  auto s = idl_schema(idl, "a::b::Root");
  ASSERT_TRUE(s.ok()) << s.error().message;
  const std::string want =
      "module a {\nmodule b {\n\n"
      "// A box.\n// Two lines of comment.\nstruct Box {\n  long x;  // [px]\n};\n\n"
      "enum Mode { M_ONE, M_TWO };\n\n"
      "struct Inner { Box box; /* a { brace } in a comment */ };\n\n"
      "// The root.\nstruct Root {\n  @key string<8> id;\n  sequence<Inner, 4> inners;\n  Mode mode;\n};\n"
      "};\n};\n";
  EXPECT_EQ(*s, want);
}

TEST(IdlSchemaTest, EveryTopicTypeOfTheProjectIdl) {
  const std::string idl = project_idl();
  ASSERT_FALSE(idl.empty());
  auto frame = idl_schema(idl, "afeis::msg::GestureFrame");
  ASSERT_TRUE(frame.ok()) << frame.error().message;
  EXPECT_LT(frame->find("struct Box {"), frame->find("struct GestureFrame {"));
  EXPECT_LT(frame->find("struct ClassProbability {"), frame->find("struct GestureFrame {"));
  EXPECT_EQ(frame->find("struct GestureVocabulary"), std::string::npos);
  EXPECT_EQ(frame->rfind("module afeis {\nmodule msg {\n", 0), 0u);
  auto program = idl_schema(idl, "afeis::msg::Program");
  ASSERT_TRUE(program.ok());
  for (const char* dep : {"struct Argument {", "struct Command {", "enum ProgramKind {"}) {
    EXPECT_NE(program->find(dep), std::string::npos) << dep;
    EXPECT_LT(program->find(dep), program->find("struct Program {")) << dep;
  }
  EXPECT_EQ(program->find("struct VehicleStatus"), std::string::npos);
  for (const char* t : {"GestureVocabulary", "Signal", "InterpreterState", "VehicleCapabilities", "VehicleStatus",
                        "ProgramAck", "SnapshotRequest", "CameraPreview", "KeymapSet"}) {
    EXPECT_TRUE(idl_schema(idl, std::string("afeis::msg::") + t).ok()) << t;
  }
}

TEST(IdlSchemaTest, ErrorsNameTheTypeOrTheLine) {
  auto missing = idl_schema("module m { struct A { long x; }; };", "m::B");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().message, "idl: no struct m::B");
  auto open = idl_schema("module m {\nstruct A {\n  long x;\n", "m::A");
  ASSERT_FALSE(open.ok());
  EXPECT_EQ(open.error().message, "idl:2: '{' of A is never closed");
}

}  // namespace
}  // namespace afeis::recording
