#pragma once
// Typed writers and readers of the pkm topics, created from named XML profiles.
// The Fast DDS entities stay behind a type-erased base in the .cpp (DataWriter::write and
// DataReader::take_next_sample take void*), so nodes see only the IDL types.

#include <chrono>
#include <memory>
#include <string>

#include "pkm/dds/participant.hpp"
#include "pkm/dds/status.hpp"
#include "pkm/dds/topics.hpp"

namespace pkm::dds {

class WriterBase {
 public:
  WriterBase(Participant& participant, const std::string& topic, const std::string& type,
             const std::string& profile, EndpointCallbacks callbacks);
  ~WriterBase();
  WriterBase(const WriterBase&) = delete;
  WriterBase& operator=(const WriterBase&) = delete;

  bool writeRaw(const void* sample);
  const EndpointStatus& status() const;
  /// Blocks until at least n readers are matched or the timeout passes (start-up only).
  bool waitForReaders(int n, std::chrono::milliseconds timeout) const;
  /// Reliable writers: blocks until every matched reader has acknowledged every sample
  /// written, or the timeout passes; false on timeout (command-line tools, never a cycle).
  bool waitForAcknowledgments(std::chrono::milliseconds timeout) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class ReaderBase {
 public:
  ReaderBase(Participant& participant, const std::string& topic, const std::string& type,
             const std::string& profile, EndpointCallbacks callbacks);
  ~ReaderBase();
  ReaderBase(const ReaderBase&) = delete;
  ReaderBase& operator=(const ReaderBase&) = delete;

  /// Takes the next valid sample into *out; false when there is none (never blocks).
  bool takeRaw(void* out);
  /// Waits until an unread sample is there or the timeout passes.
  bool wait(std::chrono::nanoseconds timeout);
  /// The node rejected a sample it took (malformed, stale, ...).
  void countRejected();
  const EndpointStatus& status() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

template <class T>
class Writer : public WriterBase {
 public:
  Writer(Participant& p, const std::string& topic, const std::string& profile,
         EndpointCallbacks callbacks = {})
      : WriterBase(p, topic, MessageType<T>::name(), profile, std::move(callbacks)) {}
  bool write(const T& sample) { return writeRaw(&sample); }
};

template <class T>
class Reader : public ReaderBase {
 public:
  Reader(Participant& p, const std::string& topic, const std::string& profile,
         EndpointCallbacks callbacks = {})
      : ReaderBase(p, topic, MessageType<T>::name(), profile, std::move(callbacks)) {}
  bool take(T& out) { return takeRaw(&out); }
  /// Drains the reader, keeping the newest sample; false when there was none.
  bool takeLatest(T& out) {
    bool any = false;
    while (takeRaw(&out)) any = true;
    return any;
  }
};

}  // namespace pkm::dds
