#pragma once
// An MCAP file writer: Header, Schema and Channel records in the data section, messages in
// uncompressed chunks each followed by its Message Index records, then Data End (with the data
// section's CRC), a summary section (schemas, channels, statistics, chunk indexes), Summary
// Offset records and the Footer (with the summary's CRC).
//
// Write failures (a full disk, a file-size limit): write() throws McapError, and the file is
// then cut back to the last complete chunk and finished with a summary that describes only
// what is in the file; if even that summary does not fit, the newest chunks are dropped until
// it does. So a failed recording is still a readable, indexed MCAP file of what fitted.

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "pkm/mcap/crc32.hpp"
#include "pkm/mcap/records.hpp"

namespace pkm::mcap {

struct WriterOptions {
  std::string profile;                  ///< Header.profile ("" : no well-known profile)
  std::string library = "pkm";          ///< Header.library
  std::size_t chunk_size = 256 * 1024;  ///< a chunk is written once its records exceed this
  /// CRCs of the data section, the chunks and the summary (false writes 0: "not computed", as
  /// the spec allows; the tests use it to reach the reader's structural checks).
  bool crcs = true;
};

class Writer {
 public:
  /// Creates (truncates) `path` and writes the magic and the Header. Throws McapError with the
  /// system's reason (permission denied, no such directory, ...) if that fails.
  Writer(const std::string& path, WriterOptions options = {});
  /// Finishes the file if close() was not called (errors are swallowed: call close()).
  ~Writer();
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  /// Adds a Schema record (ids from 1). Throws McapError on a write failure.
  std::uint16_t addSchema(const std::string& name, const std::string& encoding,
                          const std::string& data);
  /// Adds a Channel record (ids from 0). Throws McapError on a write failure.
  std::uint16_t addChannel(std::uint16_t schema_id, const std::string& topic,
                           const std::string& message_encoding,
                           const std::map<std::string, std::string>& metadata = {});
  /// Appends a Message to the open chunk (sequence numbers per channel from 0); writes the chunk
  /// when it is full. Throws McapError on a write failure (the file is then finished with what
  /// fitted, see above; further calls throw).
  void write(std::uint16_t channel_id, std::uint64_t log_time, std::uint64_t publish_time,
             const std::uint8_t* data, std::size_t size);
  /// Writes the open chunk now (if it holds messages): a writer that wants what it has to be
  /// in the file by some time calls this. Throws McapError on a write failure (as write()).
  void endChunk() { flushChunk(); }
  /// Writes the open chunk, Data End, the summary and the Footer; closes the file. Idempotent.
  /// Throws McapError on a write failure (after finishing the file with what fitted).
  void close();

  /// Messages given to write() (those lost to a write failure included).
  std::uint64_t messageCount() const { return stats_.message_count; }
  /// Bytes in the file so far (chunks written, not the open one).
  std::uint64_t bytesWritten() const { return offset_; }
  /// Messages lost to a write failure (in the open or a dropped chunk); 0 without one.
  std::uint64_t messagesLost() const { return lost_; }
  bool failed() const { return failed_; }

 private:
  struct ChunkIndexEntry {
    std::uint64_t start_time = 0, end_time = 0, chunk_start = 0, chunk_length = 0;
    std::map<std::uint16_t, std::uint64_t> index_offsets;
    std::uint64_t index_length = 0, records_size = 0;
    std::uint64_t messages = 0;
    std::map<std::uint16_t, std::uint64_t> channel_counts;
    std::uint64_t end_offset = 0;  ///< file offset after its message indexes
    Crc32 crc_after;               ///< data section CRC up to end_offset
  };

  void appendToFile(const std::vector<std::uint8_t>& bytes);  // throws on failure
  void flushChunk();
  void finishAfterFailure(const std::string& reason);
  std::vector<std::uint8_t> tail(const std::vector<ChunkIndexEntry>& chunks, const Crc32& data_crc,
                                 std::uint64_t data_end) const;

  std::string path_;
  WriterOptions options_;
  int fd_ = -1;
  bool closed_ = false;
  bool failed_ = false;
  std::uint64_t offset_ = 0;
  Crc32 data_crc_;
  std::uint64_t committed_ = 0;  ///< end of the last complete chunk (or of the prelude)
  Crc32 committed_crc_;
  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  std::vector<std::uint8_t> schema_channel_records_;  ///< copies for the summary
  std::vector<std::uint32_t> sequence_;
  Statistics stats_;
  std::uint64_t lost_ = 0;
  // The open chunk.
  std::vector<std::uint8_t> chunk_;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_;
  std::uint64_t chunk_start_time_ = 0, chunk_end_time_ = 0, chunk_messages_ = 0;
  std::vector<ChunkIndexEntry> chunks_;
};

}  // namespace pkm::mcap
