#pragma once
// Untyped readers and writers of the pkm topics for recording and replay: samples are the
// serialized payload exactly as Fast DDS put it on the wire (CDR, with its 4-byte
// encapsulation header), under the registered name of the IDL type, so they match the typed
// endpoints of the services. Topic and type names are what the participant really uses
// (read back from the Fast DDS topic), so the recording names what was on the wire.

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "pkm/dds/participant.hpp"
#include "pkm/dds/status.hpp"
#include "pkm/dds/topics.hpp"

namespace pkm::dds {

/// One received sample, on a Fast DDS thread.
struct RawSample {
  const std::uint8_t* data;
  std::size_t size;
  std::int64_t source_time_ns;     ///< the writer's source timestamp (Unix epoch, ns)
  std::int64_t reception_time_ns;  ///< when this participant received it (Unix epoch, ns)
};

class RawReader {
 public:
  /// `type` is the registered name of an IDL type (MessageType<T>::name()); the callback runs
  /// on a Fast DDS thread for every valid sample (keep it short: copy and return).
  RawReader(Participant& participant, const std::string& topic, const std::string& type,
            const std::string& profile, std::function<void(const RawSample&)> on_sample);
  ~RawReader();
  RawReader(const RawReader&) = delete;
  RawReader& operator=(const RawReader&) = delete;

  const std::string& topicName() const;
  const std::string& typeName() const;
  const EndpointStatus& status() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class RawWriter {
 public:
  RawWriter(Participant& participant, const std::string& topic, const std::string& type,
            const std::string& profile);
  ~RawWriter();
  RawWriter(const RawWriter&) = delete;
  RawWriter& operator=(const RawWriter&) = delete;

  /// Publishes a serialized sample (encapsulation header included); false if Fast DDS refused.
  bool write(const std::uint8_t* data, std::size_t size);
  /// Blocks until at least n readers are matched or the timeout passes (start-up only).
  bool waitForReaders(int n, std::chrono::milliseconds timeout) const;
  /// Blocks until reliable readers have acknowledged every sample or the timeout passes.
  bool waitForAcknowledgments(std::chrono::milliseconds timeout);
  const std::string& topicName() const;
  const std::string& typeName() const;
  const EndpointStatus& status() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Decodes a serialized sample (as RawReader delivers it, encapsulation header included) into
/// the IDL type registered as `type`; false if the bytes are not a valid sample of it.
bool decodeRaw(const std::string& type, const std::uint8_t* data, std::size_t size, void* out);

template <class T>
bool decode(const std::uint8_t* data, std::size_t size, T& out) {
  return decodeRaw(MessageType<T>::name(), data, size, &out);
}

}  // namespace pkm::dds
