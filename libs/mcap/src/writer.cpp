#include "pkm/mcap/writer.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "encode.hpp"

namespace pkm::mcap {

using detail::Encoder;

namespace {

/// write(2) of every byte; false with errno set on failure.
bool writeAll(int fd, const std::uint8_t* p, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    p += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

}  // namespace

Writer::Writer(const std::string& path, WriterOptions options)
    : path_(path), options_(std::move(options)) {
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw McapError(std::string("cannot create: ") + std::strerror(errno));
  std::vector<std::uint8_t> b;
  Encoder e(b);
  e.raw(kMagic, sizeof kMagic);
  const auto at = e.begin(Op::kHeader);
  e.str(options_.profile);
  e.str(options_.library);
  e.end(at);
  try {
    appendToFile(b);
  } catch (...) {
    ::close(fd_);
    fd_ = -1;
    throw;
  }
  committed_ = offset_;
  committed_crc_ = data_crc_;
}

Writer::~Writer() {
  try {
    close();
  } catch (...) {  // NOLINT(bugprone-empty-catch): close() already finished what it could
  }
}

void Writer::appendToFile(const std::vector<std::uint8_t>& bytes) {
  if (!writeAll(fd_, bytes.data(), bytes.size())) {
    throw McapError(std::string("write failed: ") + std::strerror(errno));
  }
  data_crc_.update(bytes.data(), bytes.size());
  offset_ += bytes.size();
}

std::uint16_t Writer::addSchema(const std::string& name, const std::string& encoding,
                                const std::string& data) {
  if (failed_ || closed_) throw McapError("the recording is finished");
  flushChunk();
  Schema s{static_cast<std::uint16_t>(schemas_.size() + 1), name, encoding, data};
  std::vector<std::uint8_t> b;
  Encoder e(b);
  const auto at = e.begin(Op::kSchema);
  e.u16(s.id);
  e.str(s.name);
  e.str(s.encoding);
  e.str(s.data);  // Bytes: uint32 length prefix, as String
  e.end(at);
  try {
    appendToFile(b);
  } catch (const McapError& err) {
    finishAfterFailure(err.what());
    throw;
  }
  committed_ = offset_;
  committed_crc_ = data_crc_;
  schema_channel_records_.insert(schema_channel_records_.end(), b.begin(), b.end());
  schemas_.push_back(s);
  ++stats_.schema_count;
  return s.id;
}

std::uint16_t Writer::addChannel(std::uint16_t schema_id, const std::string& topic,
                                 const std::string& message_encoding,
                                 const std::map<std::string, std::string>& metadata) {
  if (failed_ || closed_) throw McapError("the recording is finished");
  flushChunk();
  Channel c{static_cast<std::uint16_t>(channels_.size()), schema_id, topic, message_encoding,
            metadata};
  std::vector<std::uint8_t> b;
  Encoder e(b);
  const auto at = e.begin(Op::kChannel);
  e.u16(c.id);
  e.u16(c.schema_id);
  e.str(c.topic);
  e.str(c.message_encoding);
  e.stringMap(c.metadata);
  e.end(at);
  try {
    appendToFile(b);
  } catch (const McapError& err) {
    finishAfterFailure(err.what());
    throw;
  }
  committed_ = offset_;
  committed_crc_ = data_crc_;
  schema_channel_records_.insert(schema_channel_records_.end(), b.begin(), b.end());
  channels_.push_back(c);
  sequence_.push_back(0);
  ++stats_.channel_count;
  return c.id;
}

void Writer::write(std::uint16_t channel_id, std::uint64_t log_time, std::uint64_t publish_time,
                   const std::uint8_t* data, std::size_t size) {
  if (failed_ || closed_) throw McapError("the recording is finished");
  if (channel_id >= channels_.size()) throw McapError("write to an unknown channel");
  if (chunk_messages_ == 0) {
    chunk_start_time_ = log_time;
    chunk_end_time_ = log_time;
  }
  chunk_start_time_ = std::min(chunk_start_time_, log_time);
  chunk_end_time_ = std::max(chunk_end_time_, log_time);
  chunk_index_[channel_id].emplace_back(log_time, chunk_.size());
  Encoder e(chunk_);
  const auto at = e.begin(Op::kMessage);
  e.u16(channel_id);
  e.u32(sequence_[channel_id]++);
  e.u64(log_time);
  e.u64(publish_time);
  e.raw(data, size);
  e.end(at);
  ++chunk_messages_;
  ++stats_.message_count;
  if (chunk_.size() >= options_.chunk_size) flushChunk();
}

void Writer::flushChunk() {
  if (chunk_messages_ == 0) return;
  ChunkIndexEntry ix;
  ix.start_time = chunk_start_time_;
  ix.end_time = chunk_end_time_;
  ix.chunk_start = offset_;
  ix.records_size = chunk_.size();
  ix.messages = chunk_messages_;
  std::vector<std::uint8_t> b;
  b.reserve(chunk_.size() + 1024);
  Encoder e(b);
  const auto at = e.begin(Op::kChunk);
  e.u64(chunk_start_time_);
  e.u64(chunk_end_time_);
  e.u64(chunk_.size());                                            // uncompressed_size
  e.u32(options_.crcs ? crc32(chunk_.data(), chunk_.size()) : 0);  // uncompressed_crc
  e.str("");                                                       // compression: none
  e.u64(chunk_.size());                                            // records: uint64 length prefix
  e.raw(chunk_.data(), chunk_.size());
  e.end(at);
  ix.chunk_length = b.size();
  for (const auto& [channel, entries] : chunk_index_) {
    ix.index_offsets[channel] = offset_ + b.size();
    ix.channel_counts[channel] = entries.size();
    const auto mat = e.begin(Op::kMessageIndex);
    e.u16(channel);
    e.u32(static_cast<std::uint32_t>(entries.size() * 16));
    for (const auto& [t, off] : entries) {
      e.u64(t);
      e.u64(off);
    }
    e.end(mat);
  }
  ix.index_length = b.size() - ix.chunk_length;
  const std::uint64_t messages = chunk_messages_;
  chunk_.clear();
  chunk_index_.clear();
  chunk_messages_ = 0;
  try {
    appendToFile(b);
  } catch (const McapError& err) {
    lost_ += messages;
    finishAfterFailure(err.what());
    throw;
  }
  committed_ = offset_;
  committed_crc_ = data_crc_;
  ix.end_offset = offset_;
  ix.crc_after = data_crc_;
  chunks_.push_back(std::move(ix));
}

std::vector<std::uint8_t> Writer::tail(const std::vector<ChunkIndexEntry>& chunks,
                                       const Crc32& data_crc, std::uint64_t data_end) const {
  std::vector<std::uint8_t> b;
  Encoder e(b);
  auto at = e.begin(Op::kDataEnd);
  e.u32(options_.crcs ? data_crc.value() : 0);
  e.end(at);
  const std::uint64_t summary_start = data_end + b.size();
  auto pos = [&] { return data_end + b.size(); };
  struct Group {
    Op op;
    std::uint64_t start, length;
  };
  std::vector<Group> groups;
  // Schemas, then channels: the same records as in the data section.
  std::uint64_t g = pos();
  std::size_t schema_bytes = 0;
  for (std::size_t i = 0, n = 0; i < schema_channel_records_.size(); i += 9 + n) {
    n = 0;
    for (int k = 0; k < 8; ++k)
      n |= static_cast<std::uint64_t>(schema_channel_records_[i + 1 + k]) << (8 * k);
    if (schema_channel_records_[i] == static_cast<std::uint8_t>(Op::kSchema)) {
      e.raw(&schema_channel_records_[i], 9 + n);
      schema_bytes += 9 + n;
    }
  }
  if (schema_bytes > 0) groups.push_back({Op::kSchema, g, pos() - g});
  g = pos();
  for (std::size_t i = 0, n = 0; i < schema_channel_records_.size(); i += 9 + n) {
    n = 0;
    for (int k = 0; k < 8; ++k)
      n |= static_cast<std::uint64_t>(schema_channel_records_[i + 1 + k]) << (8 * k);
    if (schema_channel_records_[i] == static_cast<std::uint8_t>(Op::kChannel)) {
      e.raw(&schema_channel_records_[i], 9 + n);
    }
  }
  if (pos() > g) groups.push_back({Op::kChannel, g, pos() - g});
  // Statistics of what is in the file.
  Statistics st;
  st.schema_count = stats_.schema_count;
  st.channel_count = stats_.channel_count;
  st.chunk_count = static_cast<std::uint32_t>(chunks.size());
  for (const auto& c : chunks) {
    if (st.message_count == 0 || c.start_time < st.message_start_time)
      st.message_start_time = c.start_time;
    st.message_end_time = std::max(st.message_end_time, c.end_time);
    st.message_count += c.messages;
    for (const auto& [ch, n] : c.channel_counts) st.channel_message_counts[ch] += n;
  }
  g = pos();
  at = e.begin(Op::kStatistics);
  e.u64(st.message_count);
  e.u16(st.schema_count);
  e.u32(st.channel_count);
  e.u32(st.attachment_count);
  e.u32(st.metadata_count);
  e.u32(st.chunk_count);
  e.u64(st.message_start_time);
  e.u64(st.message_end_time);
  e.u32(static_cast<std::uint32_t>(st.channel_message_counts.size() * 10));
  for (const auto& [ch, n] : st.channel_message_counts) {
    e.u16(ch);
    e.u64(n);
  }
  e.end(at);
  groups.push_back({Op::kStatistics, g, pos() - g});
  g = pos();
  for (const auto& c : chunks) {
    at = e.begin(Op::kChunkIndex);
    e.u64(c.start_time);
    e.u64(c.end_time);
    e.u64(c.chunk_start);
    e.u64(c.chunk_length);
    e.u32(static_cast<std::uint32_t>(c.index_offsets.size() * 10));
    for (const auto& [ch, off] : c.index_offsets) {
      e.u16(ch);
      e.u64(off);
    }
    e.u64(c.index_length);
    e.str("");
    e.u64(c.records_size);  // compressed_size (no compression)
    e.u64(c.records_size);  // uncompressed_size
    e.end(at);
  }
  if (!chunks.empty()) groups.push_back({Op::kChunkIndex, g, pos() - g});
  const std::uint64_t summary_offset_start = pos();
  for (const auto& gr : groups) {
    at = e.begin(Op::kSummaryOffset);
    e.u8(static_cast<std::uint8_t>(gr.op));
    e.u64(gr.start);
    e.u64(gr.length);
    e.end(at);
  }
  const std::size_t summary_at = static_cast<std::size_t>(summary_start - data_end);
  e.u8(static_cast<std::uint8_t>(Op::kFooter));
  e.u64(8 + 8 + 4);  // the length is covered by the CRC: written, not patched
  e.u64(summary_start);
  e.u64(summary_offset_start);
  // Summary CRC: from the summary's start through the Footer's summary_offset_start field.
  e.u32(options_.crcs ? crc32(b.data() + summary_at, b.size() - summary_at) : 0);
  e.raw(kMagic, sizeof kMagic);
  return b;
}

void Writer::close() {
  if (closed_) return;
  if (failed_) {
    closed_ = true;
    return;
  }
  try {
    flushChunk();
    appendToFile(tail(chunks_, data_crc_, offset_));
  } catch (const McapError& err) {
    if (!failed_) finishAfterFailure(err.what());
    closed_ = true;
    throw;
  }
  closed_ = true;
  const int rc = ::close(fd_);
  fd_ = -1;
  if (rc != 0) throw McapError(std::string("close failed: ") + std::strerror(errno));
}

void Writer::finishAfterFailure(const std::string& reason) {
  failed_ = true;
  lost_ += chunk_messages_;
  chunk_.clear();
  chunk_index_.clear();
  chunk_messages_ = 0;
  // Cut back to the last complete chunk and write the summary of what is there; drop the
  // newest chunks until the summary fits.
  std::vector<ChunkIndexEntry> kept = chunks_;
  std::uint64_t end = committed_;
  Crc32 crc = committed_crc_;
  for (;;) {
    if (::ftruncate(fd_, static_cast<off_t>(end)) == 0 &&
        ::lseek(fd_, static_cast<off_t>(end), SEEK_SET) == static_cast<off_t>(end)) {
      const auto t = tail(kept, crc, end);
      if (writeAll(fd_, t.data(), t.size())) break;
    }
    if (kept.empty()) break;  // not even the prelude and a summary fit: nothing to save
    lost_ += kept.back().messages;
    kept.pop_back();
    if (kept.empty()) {
      // Back to the schemas and channels only: their end is the first chunk's start.
      end = chunks_.front().chunk_start;
      crc = Crc32();
      // Recompute the CRC of the prelude: re-read what is in the file.
      std::vector<std::uint8_t> prelude(end);
      if (::pread(fd_, prelude.data(), end, 0) == static_cast<ssize_t>(end))
        crc.update(prelude.data(), end);
    } else {
      end = kept.back().end_offset;
      crc = kept.back().crc_after;
    }
  }
  chunks_ = kept;
  ::close(fd_);
  fd_ = -1;
  (void)reason;
}

}  // namespace pkm::mcap
