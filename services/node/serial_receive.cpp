#include "serial_receive.hpp"

#include <fastdds/rtps/network/SenderResource.h>
#include <fastdds/rtps/transport/ChainingTransport.h>
#include <fastdds/rtps/transport/ChainingTransportDescriptor.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>

namespace afeis::services {

namespace rtps = eprosima::fastdds::rtps;
namespace frtps = eprosima::fastrtps::rtps;

namespace {

// The low-level transport, with every received datagram handed on under `lock`.
class SerialReceiveTransport : public rtps::ChainingTransport {
 public:
  SerialReceiveTransport(const rtps::ChainingTransportDescriptor& d, std::shared_ptr<std::mutex> lock)
      : rtps::ChainingTransport(d), lock_(std::move(lock)) {}

  rtps::TransportDescriptorInterface* get_configuration() override { return low_level_transport_->get_configuration(); }

  bool send(frtps::SenderResource* low, const frtps::octet* buffer, uint32_t size, frtps::LocatorsIterator* begin,
            frtps::LocatorsIterator* end, const std::chrono::steady_clock::time_point& timeout) override {
    return low->send(buffer, size, begin, end, timeout);
  }

  void receive(rtps::TransportReceiverInterface* next, const frtps::octet* buffer, uint32_t size,
               const frtps::Locator_t& local, const frtps::Locator_t& remote) override {
    std::lock_guard<std::mutex> hold(*lock_);
    next->OnDataReceived(buffer, size, local, remote);
  }

 private:
  std::shared_ptr<std::mutex> lock_;
};

// What ChainingTransport's constructor takes: the low-level descriptor
// (this one is never registered itself, so it builds nothing).
struct LowLevel : rtps::ChainingTransportDescriptor {
  using rtps::ChainingTransportDescriptor::ChainingTransportDescriptor;
  rtps::TransportInterface* create_transport() const override { return nullptr; }
};

// A descriptor of type Base (so that Fast DDS still sees an SHM transport
// where there is one: it decides by the descriptor's type whether to use
// other participants' shared-memory locators) that builds Base's transport
// behind the lock.
template <typename Base>
class SerialReceiveDescriptor : public Base {
 public:
  SerialReceiveDescriptor(const Base& base, std::shared_ptr<std::mutex> lock) : Base(base), lock_(std::move(lock)) {}
  rtps::TransportInterface* create_transport() const override {
    auto plain = std::make_shared<Base>(static_cast<const Base&>(*this));
    return new SerialReceiveTransport(LowLevel(plain), lock_);
  }

 private:
  std::shared_ptr<std::mutex> lock_;
};

template <typename Base>
bool wrap(std::shared_ptr<rtps::TransportDescriptorInterface>* d, const std::shared_ptr<std::mutex>& lock) {
  const auto* base = dynamic_cast<const Base*>(d->get());
  if (base == nullptr) return false;
  *d = std::make_shared<SerialReceiveDescriptor<Base>>(*base, lock);
  return true;
}

}  // namespace

void serialize_receive(eprosima::fastdds::dds::DomainParticipantQos* qos) {
  auto lock = std::make_shared<std::mutex>();
  for (auto& d : qos->transport().user_transports) {
    if (!wrap<rtps::SharedMemTransportDescriptor>(&d, lock)) wrap<rtps::UDPv4TransportDescriptor>(&d, lock);
  }
}

}  // namespace afeis::services
