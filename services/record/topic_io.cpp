// The topics of topics.hpp as TopicIo: one template over the generated types.
#include "topic_io.hpp"

#include <optional>

namespace afeis::services {
namespace {

template <typename P>
class TopicIoOf : public TopicIo {
 public:
  TopicIoOf(const Topic<P>& t, const char* key, Stage stage) : t_(t), key_(key), stage_(stage) {}
  const char* topic() const override { return t_.name; }
  std::string type() const override { return P().getName(); }
  const char* key() const override { return key_; }
  Stage stage() const override { return stage_; }
  Status open_reader(Node& node) override { return node.open(t_, &reader_); }
  Status open_writer(Node& node) override { return node.open(t_, &writer_); }
  int matched() const override { return writer_ ? writer_->matched() : 0; }

  Result<int> take(const std::function<void(std::string, std::int64_t, std::int64_t)>& f) override {
    // Liveliness and deadline news are the console's to show; a recorder
    // that kept them would hold one a second per silent vehicle for a whole dive.
    (void)reader_->events();
    std::optional<Error> failed;
    AFEIS_TRY(n, reader_->take([&](const typename P::type& sample, const eprosima::fastdds::dds::SampleInfo& info) {
      auto cdr = encode_cdr<P>(sample);
      if (!cdr.ok()) {
        failed = Error{std::string(t_.name) + ": " + cdr.error().message};
        return;
      }
      f(std::move(*cdr), info.source_timestamp.to_ns(), info.reception_timestamp.to_ns());
    }));
    if (failed) return *failed;
    return *n;
  }

  Status publish(std::string_view cdr) override {
    AFEIS_TRY(sample, decode_cdr<P>(cdr, t_.name));
    return writer_->write(*sample);
  }

 private:
  Topic<P> t_;
  const char* key_;
  Stage stage_;
  Reader<typename P::type>* reader_ = nullptr;
  Writer<typename P::type>* writer_ = nullptr;
};

template <typename P>
std::unique_ptr<TopicIo> io(const Topic<P>& t, const char* key, Stage stage) {
  return std::make_unique<TopicIoOf<P>>(t, key, stage);
}

}  // namespace

std::vector<std::unique_ptr<TopicIo>> all_topic_ios() {
  std::vector<std::unique_ptr<TopicIo>> out;
  out.push_back(io(topic::kFrames, "source_id", Stage::kRecognizer));
  out.push_back(io(topic::kVocabulary, "source_id", Stage::kRecognizer));
  out.push_back(io(topic::kPreview, "source_id", Stage::kRecognizer));
  out.push_back(io(topic::kSignals, "interpreter_id", Stage::kInterpreter));
  out.push_back(io(topic::kState, "interpreter_id", Stage::kInterpreter));
  out.push_back(io(topic::kPrograms, "vehicle_id", Stage::kInterpreter));
  // The console's ABORT: an order to the vehicles, replayed with the programs.
  out.push_back(io(topic::kAbort, "vehicle_id", Stage::kInterpreter));
  out.push_back(io(topic::kKeymaps, "interpreter_id", Stage::kInterpreter));
  out.push_back(io(topic::kCapabilities, "vehicle_id", Stage::kVehicle));
  out.push_back(io(topic::kStatus, "vehicle_id", Stage::kVehicle));
  out.push_back(io(topic::kAcks, "vehicle_id", Stage::kVehicle));
  out.push_back(io(topic::kSnapshots, "vehicle_id", Stage::kVehicle));
  return out;
}

}  // namespace afeis::services
