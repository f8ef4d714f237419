// Every AFEIS topic as the recorder and the replayer see it: CDR bytes in
// and out, as the wire carries them (the encapsulation header and the body
// the generated type support writes), with the stage of the pipeline that
// writes the topic (docs/recording.md).
#pragma once

#include <cstdint>
#include <cstring>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "afeis/common/result.hpp"
#include "node.hpp"
#include "topics.hpp"

namespace afeis::services {

// The services of the pipeline, in the order data flows through them.
enum class Stage { kRecognizer, kInterpreter, kVehicle };

class TopicIo {
 public:
  virtual ~TopicIo() = default;
  virtual const char* topic() const = 0;
  // The IDL type's scoped name: "afeis::msg::GestureFrame".
  virtual std::string type() const = 0;
  virtual const char* key() const = 0;  // the @key field
  virtual Stage stage() const = 0;

  // A reader with the topic's QoS profile. Error: the node's, naming the topic.
  virtual Status open_reader(Node& node) = 0;
  // Takes every sample that arrived and passes each on as CDR with the
  // writer's source time and our reception time [ns since the epoch].
  // Error: the reader's, or a sample that cannot be serialized.
  virtual Result<int> take(const std::function<void(std::string cdr, std::int64_t source_ns,
                                                    std::int64_t reception_ns)>& f) = 0;
  // A writer with the topic's QoS profile.
  virtual Status open_writer(Node& node) = 0;
  // Decodes `cdr` and writes the sample. Error: bytes that are no sample of
  // the type, or the write's (naming the topic).
  virtual Status publish(std::string_view cdr) = 0;
  virtual int matched() const = 0;  // readers matched by the writer
};

// One per topic of topics.hpp, in pipeline order.
std::vector<std::unique_ptr<TopicIo>> all_topic_ios();

// The sample in `cdr`, decoded with P (a generated PubSubType). Error: bytes
// that are no sample of the type, naming `where`.
template <typename P>
Result<typename P::type> decode_cdr(std::string_view cdr, const std::string& where) {
  P pubsub;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(cdr.size()));
  if (!cdr.empty()) std::memcpy(payload.data, cdr.data(), cdr.size());
  payload.length = static_cast<std::uint32_t>(cdr.size());
  typename P::type sample;
  bool ok = false;
  try {
    ok = cdr.size() >= 4 && pubsub.deserialize(&payload, &sample);
  } catch (const std::exception&) {
    ok = false;
  }
  if (!ok) return Error{where + ": " + std::to_string(cdr.size()) + " bytes that are no " + pubsub.getName()};
  return sample;
}

// `sample` as CDR, as P puts it on the wire.
template <typename P>
Result<std::string> encode_cdr(const typename P::type& sample) {
  P pubsub;
  auto* data = const_cast<typename P::type*>(&sample);  // serialize() takes a void* and only reads it
  eprosima::fastrtps::rtps::SerializedPayload_t payload(pubsub.getSerializedSizeProvider(data)());
  if (!pubsub.serialize(data, &payload)) return Error{std::string("cannot serialize a ") + pubsub.getName()};
  return std::string(reinterpret_cast<const char*>(payload.data), payload.length);
}

}  // namespace afeis::services
