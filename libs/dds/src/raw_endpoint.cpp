#include "pkm/dds/raw_endpoint.hpp"

#include <chrono>
#include <cstring>
#include <map>
#include <mutex>
#include <thread>
#include <vector>

#include <fastdds/dds/core/status/StatusMask.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>

#include "type_registry.hpp"

namespace pkm::dds {

using namespace eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::SerializedPayload_t;
using eprosima::fastrtps::types::ReturnCode_t;

namespace {

struct Bytes {
  std::vector<std::uint8_t> data;
};

/// A type that carries the serialized payload untouched, under the name, maximum size and
/// type-information settings of the pkm type it stands for (so it matches the same peers and
/// announces what the typed endpoints announce).
class RawType : public TopicDataType {
 public:
  explicit RawType(const TypeSupport& typed) {
    setName(typed.get_type_name().c_str());
    m_typeSize = typed->m_typeSize;
    m_isGetKeyDefined = false;
    auto_fill_type_object(typed->auto_fill_type_object());
    auto_fill_type_information(typed->auto_fill_type_information());
  }
  bool serialize(void* data, SerializedPayload_t* payload) override {
    const auto& b = static_cast<Bytes*>(data)->data;
    if (b.size() < 4 || b.size() > payload->max_size) return false;
    std::memcpy(payload->data, b.data(), b.size());
    payload->length = static_cast<std::uint32_t>(b.size());
    // Byte 1 of the encapsulation header: 0x01 little-endian CDR, 0x00 big-endian.
    payload->encapsulation = (b[1] & 1) != 0 ? CDR_LE : CDR_BE;
    return true;
  }
  bool deserialize(SerializedPayload_t* payload, void* data) override {
    auto& b = static_cast<Bytes*>(data)->data;
    b.assign(payload->data, payload->data + payload->length);
    return true;
  }
  std::function<std::uint32_t()> getSerializedSizeProvider(void* data) override {
    const auto n = static_cast<std::uint32_t>(static_cast<Bytes*>(data)->data.size());
    return [n] { return n; };
  }
  void* createData() override { return new Bytes(); }
  void deleteData(void* data) override { delete static_cast<Bytes*>(data); }
  bool getKey(void*, eprosima::fastrtps::rtps::InstanceHandle_t*, bool) override { return false; }
};

std::int64_t toNs(const eprosima::fastrtps::rtps::Time_t& t) {
  return static_cast<std::int64_t>(t.seconds()) * 1000000000LL + t.nanosec();
}

std::int64_t systemNowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

StatusMask rawMask() {
  return StatusMask::data_available()
         << StatusMask::subscription_matched() << StatusMask::publication_matched();
}

}  // namespace

struct RawReader::Impl : public DataReaderListener {
  EndpointStatus status;
  std::function<void(const RawSample&)> on_sample;
  std::string topic, type;
  Subscriber* subscriber = nullptr;
  DataReader* reader = nullptr;
  std::mutex take_mutex;  // two receive threads (unicast, multicast) may call in at once
  Bytes sample;           // reused under take_mutex

  void on_subscription_matched(DataReader*, const SubscriptionMatchedStatus& info) override {
    status.matched = info.current_count;
  }
  void on_data_available(DataReader* r) override {
    const std::lock_guard<std::mutex> lock(take_mutex);
    SampleInfo info;
    while (r->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      ++status.samples;
      status.last_sample_ns = steadyNowNs();
      const std::int64_t rx = toNs(info.reception_timestamp);
      on_sample({sample.data.data(), sample.data.size(), toNs(info.source_timestamp),
                 rx > 0 ? rx : systemNowNs()});
    }
  }
};

RawReader::RawReader(Participant& p, const std::string& topic, const std::string& type,
                     const std::string& profile, std::function<void(const RawSample&)> on_sample)
    : impl_(std::make_unique<Impl>()) {
  impl_->on_sample = std::move(on_sample);
  p.requireReaderProfile(profile);
  Topic* t = p.topic(topic, TypeSupport(new RawType(makeTypeSupport(type, p.ros2Names()))));
  impl_->topic = t->get_name();
  impl_->type = t->get_type_name();
  impl_->subscriber = p.subscriber();
  impl_->reader =
      p.subscriber()->create_datareader_with_profile(t, profile, impl_.get(), rawMask());
  if (impl_->reader == nullptr) {
    throw DdsError("cannot create a reader on " + topic + " with profile '" + profile + "'");
  }
}

RawReader::~RawReader() {
  if (impl_->reader != nullptr) {
    impl_->reader->set_listener(nullptr);
    impl_->subscriber->delete_datareader(impl_->reader);
  }
}

const std::string& RawReader::topicName() const {
  return impl_->topic;
}
const std::string& RawReader::typeName() const {
  return impl_->type;
}
const EndpointStatus& RawReader::status() const {
  return impl_->status;
}

struct RawWriter::Impl : public DataWriterListener {
  EndpointStatus status;
  std::string topic, type;
  Publisher* publisher = nullptr;
  DataWriter* writer = nullptr;
  Bytes sample;

  void on_publication_matched(DataWriter*, const PublicationMatchedStatus& info) override {
    status.matched = info.current_count;
  }
};

RawWriter::RawWriter(Participant& p, const std::string& topic, const std::string& type,
                     const std::string& profile)
    : impl_(std::make_unique<Impl>()) {
  p.requireWriterProfile(profile);
  Topic* t = p.topic(topic, TypeSupport(new RawType(makeTypeSupport(type, p.ros2Names()))));
  impl_->topic = t->get_name();
  impl_->type = t->get_type_name();
  impl_->publisher = p.publisher();
  impl_->writer = p.publisher()->create_datawriter_with_profile(t, profile, impl_.get(), rawMask());
  if (impl_->writer == nullptr) {
    throw DdsError("cannot create a writer on " + topic + " with profile '" + profile + "'");
  }
}

RawWriter::~RawWriter() {
  if (impl_->writer != nullptr) {
    impl_->writer->set_listener(nullptr);
    impl_->publisher->delete_datawriter(impl_->writer);
  }
}

bool RawWriter::write(const std::uint8_t* data, std::size_t size) {
  impl_->sample.data.assign(data, data + size);
  const bool ok = impl_->writer->write(&impl_->sample);
  if (ok) ++impl_->status.samples;
  return ok;
}

bool RawWriter::waitForReaders(int n, std::chrono::milliseconds timeout) const {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (impl_->status.matched < n) {
    if (std::chrono::steady_clock::now() >= until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));  // start-up only
  }
  return true;
}

bool RawWriter::waitForAcknowledgments(std::chrono::milliseconds timeout) {
  const auto ms = timeout.count();
  const eprosima::fastrtps::Duration_t d(static_cast<int32_t>(ms / 1000),
                                         static_cast<uint32_t>((ms % 1000) * 1000000));
  return impl_->writer->wait_for_acknowledgments(d) == ReturnCode_t::RETCODE_OK;
}

const std::string& RawWriter::topicName() const {
  return impl_->topic;
}
const std::string& RawWriter::typeName() const {
  return impl_->type;
}
const EndpointStatus& RawWriter::status() const {
  return impl_->status;
}

bool decodeRaw(const std::string& type, const std::uint8_t* data, std::size_t size, void* out) {
  static std::mutex mutex;  // one TypeSupport per type, made on first use
  static std::map<std::string, TypeSupport> types;
  TypeSupport* t = nullptr;
  {
    const std::lock_guard<std::mutex> lock(mutex);
    auto it = types.find(type);
    if (it == types.end()) it = types.emplace(type, makeTypeSupport(type, false)).first;
    t = &it->second;
  }
  if (size < 4 || size > (*t)->m_typeSize) return false;
  SerializedPayload_t payload(static_cast<std::uint32_t>(size));
  std::memcpy(payload.data, data, size);
  payload.length = static_cast<std::uint32_t>(size);
  try {
    return (*t)->deserialize(&payload, out);
  } catch (const std::exception&) {  // Fast CDR throws NotEnoughMemoryException on short data
    return false;
  }
}

}  // namespace pkm::dds
