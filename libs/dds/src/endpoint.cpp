#include "pkm/dds/endpoint.hpp"

#include <chrono>
#include <thread>

#include <fastdds/dds/core/status/StatusMask.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>

#include "pkm/dds/wakeup.hpp"
#include "type_registry.hpp"

namespace pkm::dds {

using namespace eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

namespace {

// With DDS Security on, the profile exists (checked first): access control refused it.
std::string deniedBy(const Participant& p, const char* action, const std::string& topic) {
  if (p.securityIdentity().empty()) return "";
  return ": DDS Security identity '" + p.securityIdentity() + "' may not " + action + " " + topic +
         " (" + p.permissionsFile() + ")";
}

class WriterListener : public DataWriterListener {
 public:
  WriterListener(EndpointStatus& s, EndpointCallbacks& cb) : s_(s), cb_(cb) {}
  void on_publication_matched(DataWriter*, const PublicationMatchedStatus& info) override {
    s_.matched = info.current_count;
    if (cb_.on_matched) cb_.on_matched(info.current_count);
  }
  void on_offered_deadline_missed(DataWriter*, const OfferedDeadlineMissedStatus&) override {
    ++s_.deadline_missed;
    if (cb_.on_deadline_missed) cb_.on_deadline_missed();
  }

 private:
  EndpointStatus& s_;
  EndpointCallbacks& cb_;
};

class ReaderListener : public DataReaderListener {
 public:
  ReaderListener(EndpointStatus& s, EndpointCallbacks& cb) : s_(s), cb_(cb) {}
  void on_subscription_matched(DataReader*, const SubscriptionMatchedStatus& info) override {
    s_.matched = info.current_count;
    if (cb_.on_matched) cb_.on_matched(info.current_count);
  }
  void on_requested_deadline_missed(DataReader*, const RequestedDeadlineMissedStatus&) override {
    ++s_.deadline_missed;
    if (cb_.on_deadline_missed) cb_.on_deadline_missed();
  }
  void on_liveliness_changed(DataReader*, const LivelinessChangedStatus& info) override {
    ++s_.liveliness_changes;
    s_.alive_peers = info.alive_count;
    if (cb_.on_liveliness_changed)
      cb_.on_liveliness_changed(info.alive_count, info.not_alive_count);
  }
  // Fast DDS may call this holding the reader's lock: only the lock-free post, so no lock order
  // with the owning thread exists (it takes samples holding no lock of ours).
  void on_data_available(DataReader*) override {
    if (cb_.wakeup != nullptr) cb_.wakeup->notify();
  }

 private:
  EndpointStatus& s_;
  EndpointCallbacks& cb_;
};

StatusMask listenerMask() {
  return StatusMask::publication_matched()
         << StatusMask::subscription_matched() << StatusMask::offered_deadline_missed()
         << StatusMask::requested_deadline_missed() << StatusMask::liveliness_changed();
}

}  // namespace

struct WriterBase::Impl {
  EndpointStatus status;
  EndpointCallbacks callbacks;
  WriterListener listener{status, callbacks};
  Publisher* publisher = nullptr;
  DataWriter* writer = nullptr;
};

WriterBase::WriterBase(Participant& p, const std::string& topic, const std::string& type,
                       const std::string& profile, EndpointCallbacks callbacks)
    : impl_(std::make_unique<Impl>()) {
  impl_->callbacks = std::move(callbacks);
  p.requireWriterProfile(profile);
  Topic* t = p.topic(topic, makeTypeSupport(type, p.ros2Names()));
  impl_->publisher = p.publisher();
  impl_->writer =
      p.publisher()->create_datawriter_with_profile(t, profile, &impl_->listener, listenerMask());
  if (impl_->writer == nullptr) {
    throw DdsError("cannot create a writer on " + topic + " with profile '" + profile + "'" +
                   deniedBy(p, "publish", topic));
  }
}

WriterBase::~WriterBase() {
  if (impl_->writer != nullptr) impl_->publisher->delete_datawriter(impl_->writer);
}

bool WriterBase::writeRaw(const void* sample) {
  const bool ok = impl_->writer->write(const_cast<void*>(sample));
  if (ok) ++impl_->status.samples;
  return ok;
}

const EndpointStatus& WriterBase::status() const {
  return impl_->status;
}

bool WriterBase::waitForReaders(int n, std::chrono::milliseconds timeout) const {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (impl_->status.matched < n) {
    if (std::chrono::steady_clock::now() >= until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));  // start-up only
  }
  return true;
}

bool WriterBase::waitForAcknowledgments(std::chrono::milliseconds timeout) const {
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(timeout).count();
  const eprosima::fastrtps::Duration_t d(static_cast<int32_t>(ns / 1'000'000'000),
                                         static_cast<uint32_t>(ns % 1'000'000'000));
  return impl_->writer->wait_for_acknowledgments(d) == ReturnCode_t::RETCODE_OK;
}

struct ReaderBase::Impl {
  EndpointStatus status;
  EndpointCallbacks callbacks;
  ReaderListener listener{status, callbacks};
  Subscriber* subscriber = nullptr;
  DataReader* reader = nullptr;
};

ReaderBase::ReaderBase(Participant& p, const std::string& topic, const std::string& type,
                       const std::string& profile, EndpointCallbacks callbacks)
    : impl_(std::make_unique<Impl>()) {
  impl_->callbacks = std::move(callbacks);
  p.requireReaderProfile(profile);
  Topic* t = p.topic(topic, makeTypeSupport(type, p.ros2Names()));
  impl_->subscriber = p.subscriber();
  // data_available only for a reader that wakes its owner: the others are polled, and their
  // samples then stay unannounced (Fast DDS calls no listener for them).
  const StatusMask mask = impl_->callbacks.wakeup != nullptr
                              ? listenerMask() << StatusMask::data_available()
                              : listenerMask();
  impl_->reader =
      p.subscriber()->create_datareader_with_profile(t, profile, &impl_->listener, mask);
  if (impl_->reader == nullptr) {
    throw DdsError("cannot create a reader on " + topic + " with profile '" + profile + "'" +
                   deniedBy(p, "subscribe", topic));
  }
}

ReaderBase::~ReaderBase() {
  if (impl_->reader != nullptr) impl_->subscriber->delete_datareader(impl_->reader);
}

bool ReaderBase::takeRaw(void* out) {
  SampleInfo info;
  while (impl_->reader->take_next_sample(out, &info) == ReturnCode_t::RETCODE_OK) {
    if (info.valid_data) {
      ++impl_->status.samples;
      impl_->status.last_sample_ns = steadyNowNs();
      return true;
    }
  }
  return false;
}

bool ReaderBase::wait(std::chrono::nanoseconds timeout) {
  const auto ns = timeout.count();
  eprosima::fastrtps::Duration_t d(static_cast<int32_t>(ns / 1000000000),
                                   static_cast<uint32_t>(ns % 1000000000));
  return impl_->reader->wait_for_unread_message(d);
}

void ReaderBase::countRejected() {
  ++impl_->status.rejected;
}

const EndpointStatus& ReaderBase::status() const {
  return impl_->status;
}

long long steadyNowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

bool writersAlive(const EndpointStatus& s, long long now_ns, long long max_silence_ns) {
  // Liveliness counts only while a writer is matched: a killed writer is unmatched at its
  // participant's lease even when Fast DDS never reports its liveliness lost (seen once in CI:
  // a kill -9'd supervisor stayed "alive" for the gateway for 30 s, alive_count 1).
  if (s.alive_peers.load() > 0 && s.matched.load() > 0) return true;
  const long long last = s.last_sample_ns.load();
  return last != 0 && now_ns - last < max_silence_ns;
}

bool writersAlive(const EndpointStatus& s, long long max_silence_ns) {
  return writersAlive(s, steadyNowNs(), max_silence_ns);
}

bool heartbeatAlive(const EndpointStatus& s, long long now_ns, long long max_silence_ns,
                    long long max_heartbeat_silence_ns) {
  const long long last = s.last_sample_ns.load();
  if (last != 0 && now_ns - last >= max_heartbeat_silence_ns) return false;
  return writersAlive(s, now_ns, max_silence_ns);
}

bool heartbeatAlive(const EndpointStatus& s, long long max_silence_ns,
                    long long max_heartbeat_silence_ns) {
  return heartbeatAlive(s, steadyNowNs(), max_silence_ns, max_heartbeat_silence_ns);
}

}  // namespace pkm::dds
