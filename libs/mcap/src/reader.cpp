#include "pkm/mcap/reader.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>

#include "pkm/mcap/crc32.hpp"

namespace pkm::mcap {

namespace {

/// Bounds-checked little-endian reads of [pos, end) of a buffer; `what` names the record.
class Decoder {
 public:
  Decoder(const std::uint8_t* base, std::uint64_t pos, std::uint64_t end, std::string what)
      : base_(base), pos_(pos), end_(end), what_(std::move(what)) {}
  std::uint8_t u8() { return static_cast<std::uint8_t>(le(1)); }
  std::uint16_t u16() { return static_cast<std::uint16_t>(le(2)); }
  std::uint32_t u32() { return static_cast<std::uint32_t>(le(4)); }
  std::uint64_t u64() { return le(8); }
  std::string str() {
    const std::uint32_t n = u32();
    need(n);
    std::string s(reinterpret_cast<const char*>(base_ + pos_), n);
    pos_ += n;
    return s;
  }
  std::map<std::string, std::string> stringMap() {
    const std::uint32_t n = u32();
    need(n);
    Decoder d(base_, pos_, pos_ + n, what_);
    pos_ += n;
    std::map<std::string, std::string> m;
    while (d.left() > 0) {
      std::string k = d.str();
      m[k] = d.str();
    }
    return m;
  }
  std::uint64_t pos() const { return pos_; }
  std::uint64_t left() const { return end_ - pos_; }
  void skip(std::uint64_t n) {
    need(n);
    pos_ += n;
  }
  [[noreturn]] void fail(const std::string& why) const { throw McapError(what_ + ": " + why); }
  void need(std::uint64_t n) const {
    if (pos_ > end_ || n > end_ - pos_) fail("field runs past the end of the record");
  }

 private:
  std::uint64_t le(int n) {
    need(static_cast<std::uint64_t>(n));
    std::uint64_t v = 0;
    for (int i = 0; i < n; ++i) v |= static_cast<std::uint64_t>(base_[pos_ + i]) << (8 * i);
    pos_ += static_cast<std::uint64_t>(n);
    return v;
  }
  const std::uint8_t* base_;
  std::uint64_t pos_, end_;
  std::string what_;
};

struct Record {
  std::uint8_t op = 0;
  std::uint64_t start = 0;  ///< offset of the opcode
  std::uint64_t body = 0;   ///< offset of the content
  std::uint64_t length = 0;
  std::uint64_t end() const { return body + length; }
};

const char* opName(std::uint8_t op) {
  switch (static_cast<Op>(op)) {
    case Op::kHeader:
      return "Header";
    case Op::kFooter:
      return "Footer";
    case Op::kSchema:
      return "Schema";
    case Op::kChannel:
      return "Channel";
    case Op::kMessage:
      return "Message";
    case Op::kChunk:
      return "Chunk";
    case Op::kMessageIndex:
      return "Message Index";
    case Op::kChunkIndex:
      return "Chunk Index";
    case Op::kAttachment:
      return "Attachment";
    case Op::kAttachmentIndex:
      return "Attachment Index";
    case Op::kStatistics:
      return "Statistics";
    case Op::kMetadata:
      return "Metadata";
    case Op::kMetadataIndex:
      return "Metadata Index";
    case Op::kSummaryOffset:
      return "Summary Offset";
    case Op::kDataEnd:
      return "Data End";
  }
  return "unknown";
}

std::string at(const char* what, std::uint64_t offset) {
  return std::string(what) + " at byte " + std::to_string(offset);
}

/// The record at `pos` of [0, end): its opcode and a length that fits.
Record recordAt(const std::vector<std::uint8_t>& b, std::uint64_t pos, std::uint64_t end,
                const char* section) {
  if (pos > end || end - pos < 9) {
    throw McapError(std::string("truncated: ") + section + " ends inside a record header at byte " +
                    std::to_string(pos));
  }
  Decoder d(b.data(), pos, end, section);
  Record r;
  r.start = pos;
  r.op = d.u8();
  r.length = d.u64();
  r.body = pos + 9;
  if (r.length > end - r.body) {
    throw McapError(std::string("truncated: ") + opName(r.op) + " record at byte " +
                    std::to_string(pos) + " is " + std::to_string(r.length) + " bytes long, only " +
                    std::to_string(end - r.body) + " follow");
  }
  return r;
}

Schema decodeSchema(const std::vector<std::uint8_t>& b, const Record& r) {
  Decoder d(b.data(), r.body, r.end(), at("Schema", r.start));
  Schema s;
  s.id = d.u16();
  s.name = d.str();
  s.encoding = d.str();
  s.data = d.str();
  if (s.id == 0) d.fail("schema id 0 is reserved");
  return s;
}

Channel decodeChannel(const std::vector<std::uint8_t>& b, const Record& r) {
  Decoder d(b.data(), r.body, r.end(), at("Channel", r.start));
  Channel c;
  c.id = d.u16();
  c.schema_id = d.u16();
  c.topic = d.str();
  c.message_encoding = d.str();
  c.metadata = d.stringMap();
  return c;
}

bool sameSchema(const Schema& a, const Schema& b) {
  return a.id == b.id && a.name == b.name && a.encoding == b.encoding && a.data == b.data;
}
bool sameChannel(const Channel& a, const Channel& b) {
  return a.id == b.id && a.schema_id == b.schema_id && a.topic == b.topic &&
         a.message_encoding == b.message_encoding && a.metadata == b.metadata;
}

struct ChunkSeen {
  std::uint64_t start = 0, length = 0, records = 0, records_size = 0;
  std::uint64_t start_time = 0, end_time = 0;
  /// message offset within the records -> (channel, log_time)
  std::map<std::uint64_t, std::pair<std::uint16_t, std::uint64_t>> messages;
  std::map<std::uint16_t, std::uint64_t> index_offsets;  ///< Message Index records after it
  std::uint64_t index_end = 0;
};

class Parser {
 public:
  explicit Parser(const std::vector<std::uint8_t>& b) : b_(b) {}

  File run() {
    const std::uint64_t size = b_.size();
    if (size < 8 || std::memcmp(b_.data(), kMagic, 8) != 0) {
      throw McapError("not an MCAP file (no MCAP magic at the start)");
    }
    if (size < 8 + 9 + 8 || std::memcmp(b_.data() + size - 8, kMagic, 8) != 0) {
      throw McapError("truncated: no MCAP magic at the end (the recording was not finished)");
    }
    readFooter();
    readData();
    readSummary();
    return std::move(file_);
  }

 private:
  void readFooter() {
    const std::uint64_t size = b_.size();
    const std::uint64_t footer_at = size - 8 - 9 - 20;
    if (size < 8 + 9 + 9 + 20 + 8) throw McapError("truncated: too short for a Footer");
    Decoder d(b_.data(), footer_at, size - 8, "Footer");
    if (d.u8() != static_cast<std::uint8_t>(Op::kFooter) || d.u64() != 20) {
      throw McapError("truncated or corrupt: no Footer record before the closing magic");
    }
    summary_start_ = d.u64();
    summary_offset_start_ = d.u64();
    summary_crc_ = d.u32();
    footer_at_ = footer_at;
    if (summary_start_ > footer_at || summary_offset_start_ > footer_at ||
        (summary_offset_start_ != 0 && summary_offset_start_ < summary_start_)) {
      throw McapError("corrupt Footer: summary offsets point outside the file");
    }
  }

  void readData() {
    const Record h = recordAt(b_, 8, footer_at_, "data section");
    if (h.op != static_cast<std::uint8_t>(Op::kHeader)) {
      throw McapError("corrupt: the first record is not a Header");
    }
    {
      Decoder d(b_.data(), h.body, h.end(), "Header");
      file_.header.profile = d.str();
      file_.header.library = d.str();
    }
    const std::uint64_t data_limit = summary_start_ != 0 ? summary_start_ : footer_at_;
    std::uint64_t pos = h.end();
    ChunkSeen* last_chunk = nullptr;
    for (;;) {
      const Record r = recordAt(b_, pos, data_limit, "data section");
      const auto op = static_cast<Op>(r.op);
      if (op == Op::kDataEnd) {
        Decoder d(b_.data(), r.body, r.end(), at("Data End", r.start));
        const std::uint32_t crc = d.u32();
        if (crc != 0 && crc != crc32(b_.data(), r.start)) {
          throw McapError("corrupt: data section CRC mismatch (Data End at byte " +
                          std::to_string(r.start) + ")");
        }
        data_end_ = r.end();
        break;
      }
      switch (op) {
        case Op::kSchema:
          addSchema(decodeSchema(b_, r));
          break;
        case Op::kChannel:
          addChannel(decodeChannel(b_, r));
          break;
        case Op::kMessage:
          readMessage(r, nullptr, 0);
          break;
        case Op::kChunk:
          chunks_.push_back(readChunk(r));
          last_chunk = &chunks_.back();
          break;
        case Op::kMessageIndex: {
          if (last_chunk == nullptr)
            throw McapError(at("Message Index", r.start) + " without a chunk");
          Decoder d(b_.data(), r.body, r.end(), at("Message Index", r.start));
          last_chunk->index_offsets[d.u16()] = r.start;
          last_chunk->index_end = r.end();
          break;
        }
        case Op::kHeader:
        case Op::kFooter:
          throw McapError("corrupt: " + at(opName(r.op), r.start) + " inside the data section");
        default:
          break;  // attachments, metadata, unknown records: skipped, as the spec says
      }
      if (op != Op::kMessageIndex && op != Op::kChunk) last_chunk = nullptr;
      pos = r.end();
    }
    if (summary_start_ != 0 && data_end_ != summary_start_) {
      throw McapError("corrupt: the summary does not start after Data End");
    }
  }

  void addSchema(const Schema& s) {
    for (const auto& o : file_.schemas) {
      if (o.id == s.id) {
        if (!sameSchema(o, s))
          throw McapError("corrupt: two different schemas with id " + std::to_string(s.id));
        return;
      }
    }
    file_.schemas.push_back(s);
  }

  void addChannel(const Channel& c) {
    if (c.schema_id != 0 && file_.schema(c.schema_id) == nullptr) {
      throw McapError("corrupt: channel " + std::to_string(c.id) + " (" + c.topic +
                      ") names schema " + std::to_string(c.schema_id) +
                      ", which comes nowhere before");
    }
    for (const auto& o : file_.channels) {
      if (o.id == c.id) {
        if (!sameChannel(o, c))
          throw McapError("corrupt: two different channels with id " + std::to_string(c.id));
        return;
      }
    }
    file_.channels.push_back(c);
  }

  void readMessage(const Record& r, ChunkSeen* chunk, std::uint64_t offset_in_chunk) {
    Decoder d(b_.data(), r.body, r.end(), at("Message", r.start));
    Message m;
    m.channel_id = d.u16();
    m.sequence = d.u32();
    m.log_time = d.u64();
    m.publish_time = d.u64();
    m.data.assign(b_.begin() + static_cast<std::ptrdiff_t>(d.pos()),
                  b_.begin() + static_cast<std::ptrdiff_t>(r.end()));
    if (file_.channel(m.channel_id) == nullptr) {
      throw McapError("corrupt: " + at("Message", r.start) + " on channel " +
                      std::to_string(m.channel_id) + ", which comes nowhere before");
    }
    if (chunk != nullptr) {
      if (m.log_time < chunk->start_time || m.log_time > chunk->end_time) {
        throw McapError("corrupt: " + at("Message", r.start) + " outside its chunk's time range");
      }
      chunk->messages[offset_in_chunk] = {m.channel_id, m.log_time};
    }
    ++counts_[m.channel_id];
    file_.messages.push_back(std::move(m));
  }

  ChunkSeen readChunk(const Record& r) {
    Decoder d(b_.data(), r.body, r.end(), at("Chunk", r.start));
    ChunkSeen c;
    c.start = r.start;
    c.length = 9 + r.length;
    c.start_time = d.u64();
    c.end_time = d.u64();
    const std::uint64_t uncompressed_size = d.u64();
    const std::uint32_t crc = d.u32();
    const std::string compression = d.str();
    const std::uint64_t n = d.u64();
    d.need(n);
    if (!compression.empty()) {
      d.fail("compression '" + compression + "' is not supported (pkm writes uncompressed chunks)");
    }
    if (n != uncompressed_size) d.fail("records length differs from uncompressed_size");
    const std::uint64_t begin = d.pos();
    if (crc != 0 && crc != crc32(b_.data() + begin, n)) d.fail("CRC mismatch");
    c.records = begin;
    c.records_size = n;
    std::uint64_t pos = begin;
    while (pos < begin + n) {
      const Record inner = recordAt(b_, pos, begin + n, "chunk");
      switch (static_cast<Op>(inner.op)) {
        case Op::kSchema:
          addSchema(decodeSchema(b_, inner));
          break;
        case Op::kChannel:
          addChannel(decodeChannel(b_, inner));
          break;
        case Op::kMessage:
          readMessage(inner, &c, pos - begin);
          break;
        default:
          throw McapError("corrupt: " + at(opName(inner.op), inner.start) + " inside a chunk");
      }
      pos = inner.end();
    }
    return c;
  }

  void readSummary() {
    if (summary_start_ == 0) {
      if (summary_crc_ != 0) throw McapError("corrupt Footer: a summary CRC without a summary");
      return;
    }
    if (summary_crc_ != 0) {
      Crc32 crc;
      crc.update(b_.data() + summary_start_, footer_at_ - summary_start_ + 1 + 8 + 16);
      if (crc.value() != summary_crc_) throw McapError("corrupt: summary CRC mismatch");
    }
    const std::uint64_t end = summary_offset_start_ != 0 ? summary_offset_start_ : footer_at_;
    std::vector<ChunkSeen> indexed;
    bool have_stats = false;
    std::map<std::uint16_t, bool> schema_seen, channel_seen;
    for (std::uint64_t pos = summary_start_; pos < end;) {
      const Record r = recordAt(b_, pos, end, "summary section");
      switch (static_cast<Op>(r.op)) {
        case Op::kSchema: {
          const Schema s = decodeSchema(b_, r);
          const Schema* o = file_.schema(s.id);
          if (o == nullptr || !sameSchema(*o, s))
            throw McapError("corrupt: summary schema " + std::to_string(s.id) +
                            " differs from the data section's");
          break;
        }
        case Op::kChannel: {
          const Channel c = decodeChannel(b_, r);
          const Channel* o = file_.channel(c.id);
          if (o == nullptr) {
            file_.channels.push_back(c);  // a channel without messages may live in the summary only
          } else if (!sameChannel(*o, c)) {
            throw McapError("corrupt: summary channel " + std::to_string(c.id) +
                            " differs from the data section's");
          }
          break;
        }
        case Op::kStatistics:
          readStatistics(r);
          have_stats = true;
          break;
        case Op::kChunkIndex:
          checkChunkIndex(r);
          break;
        case Op::kHeader:
        case Op::kFooter:
        case Op::kDataEnd:
        case Op::kMessage:
        case Op::kChunk:
          throw McapError("corrupt: " + at(opName(r.op), r.start) + " inside the summary");
        default:
          break;
      }
      pos = r.end();
    }
    if (checked_chunks_ != chunks_.size()) {
      throw McapError("corrupt: the summary indexes " + std::to_string(checked_chunks_) + " of " +
                      std::to_string(chunks_.size()) + " chunks");
    }
    if (have_stats) {
      const Statistics& s = file_.statistics;
      if (s.message_count != file_.messages.size()) {
        throw McapError("corrupt: statistics count " + std::to_string(s.message_count) +
                        " messages, the file holds " + std::to_string(file_.messages.size()));
      }
      for (const auto& [ch, n] : counts_) {
        const auto it = s.channel_message_counts.find(ch);
        if (it == s.channel_message_counts.end() || it->second != n)
          throw McapError("corrupt: statistics message count of channel " + std::to_string(ch) +
                          " is wrong");
      }
    }
    file_.chunk_count = chunks_.size();
    // Summary Offset records: each names a group inside the summary.
    for (std::uint64_t pos = summary_offset_start_;
         summary_offset_start_ != 0 && pos < footer_at_;) {
      const Record r = recordAt(b_, pos, footer_at_, "summary offset section");
      if (r.op != static_cast<std::uint8_t>(Op::kSummaryOffset))
        throw McapError("corrupt: " + at(opName(r.op), r.start) + " in the summary offset section");
      Decoder d(b_.data(), r.body, r.end(), at("Summary Offset", r.start));
      const std::uint8_t group = d.u8();
      const std::uint64_t start = d.u64(), length = d.u64();
      if (start < summary_start_ || start + length > summary_offset_start_ ||
          (length > 0 && b_[start] != group))
        d.fail("points outside the summary or at another record");
      pos = r.end();
    }
  }

  void readStatistics(const Record& r) {
    Decoder d(b_.data(), r.body, r.end(), at("Statistics", r.start));
    Statistics& s = file_.statistics;
    s.message_count = d.u64();
    s.schema_count = d.u16();
    s.channel_count = d.u32();
    s.attachment_count = d.u32();
    s.metadata_count = d.u32();
    s.chunk_count = d.u32();
    s.message_start_time = d.u64();
    s.message_end_time = d.u64();
    const std::uint32_t n = d.u32();
    if (n % 10 != 0) d.fail("channel_message_counts is not a map of uint16 to uint64");
    for (std::uint32_t i = 0; i < n; i += 10) {
      const std::uint16_t ch = d.u16();
      s.channel_message_counts[ch] = d.u64();
    }
  }

  void checkChunkIndex(const Record& r) {
    Decoder d(b_.data(), r.body, r.end(), at("Chunk Index", r.start));
    const std::uint64_t start_time = d.u64(), end_time = d.u64();
    const std::uint64_t chunk_start = d.u64(), chunk_length = d.u64();
    std::map<std::uint16_t, std::uint64_t> offsets;
    const std::uint32_t n = d.u32();
    if (n % 10 != 0) d.fail("message_index_offsets is not a map of uint16 to uint64");
    for (std::uint32_t i = 0; i < n; i += 10) {
      const std::uint16_t ch = d.u16();
      offsets[ch] = d.u64();
    }
    const std::uint64_t index_length = d.u64();
    (void)d.str();
    (void)d.u64();
    const std::uint64_t uncompressed = d.u64();
    const ChunkSeen* c = nullptr;
    for (const auto& s : chunks_) {
      if (s.start == chunk_start) c = &s;
    }
    if (c == nullptr)
      d.fail("points at byte " + std::to_string(chunk_start) + ", where no chunk is");
    if (c->length != chunk_length || c->start_time != start_time || c->end_time != end_time ||
        c->records_size != uncompressed)
      d.fail("does not describe the chunk at byte " + std::to_string(chunk_start));
    if (offsets != c->index_offsets) d.fail("message index offsets differ from the file's");
    if (index_length != (c->index_end == 0 ? 0 : c->index_end - (c->start + c->length)))
      d.fail("message_index_length is wrong");
    // Every message index entry points at a message of that channel and log time, and every
    // message of the chunk is indexed once.
    std::size_t entries = 0;
    for (const auto& [ch, off] : offsets) {
      const Record mr = recordAt(b_, off, data_end_, "data section");
      Decoder md(b_.data(), mr.body, mr.end(), at("Message Index", off));
      if (mr.op != static_cast<std::uint8_t>(Op::kMessageIndex) || md.u16() != ch)
        md.fail("is not the message index of channel " + std::to_string(ch));
      const std::uint32_t bytes = md.u32();
      if (bytes % 16 != 0) md.fail("records is not an array of (uint64, uint64)");
      for (std::uint32_t i = 0; i < bytes; i += 16) {
        const std::uint64_t t = md.u64(), o = md.u64();
        const auto it = c->messages.find(o);
        if (it == c->messages.end() || it->second.first != ch || it->second.second != t)
          md.fail("entry " + std::to_string(i / 16) + " points at no message of channel " +
                  std::to_string(ch) + " at that time");
        ++entries;
      }
    }
    if (entries != c->messages.size()) d.fail("the message indexes miss messages of the chunk");
    ++checked_chunks_;
  }

  const std::vector<std::uint8_t>& b_;
  File file_;
  std::uint64_t summary_start_ = 0, summary_offset_start_ = 0, footer_at_ = 0, data_end_ = 0;
  std::uint32_t summary_crc_ = 0;
  std::vector<ChunkSeen> chunks_;
  std::size_t checked_chunks_ = 0;
  std::map<std::uint16_t, std::uint64_t> counts_;
};

}  // namespace

const Channel* File::channel(std::uint16_t id) const {
  for (const auto& c : channels) {
    if (c.id == id) return &c;
  }
  return nullptr;
}

const Schema* File::schema(std::uint16_t id) const {
  for (const auto& s : schemas) {
    if (s.id == id) return &s;
  }
  return nullptr;
}

File parse(const std::vector<std::uint8_t>& bytes) {
  return Parser(bytes).run();
}

File readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw McapError(std::string("cannot open: ") + std::strerror(errno));
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                  std::istreambuf_iterator<char>());
  if (in.bad()) throw McapError(std::string("read failed: ") + std::strerror(errno));
  return parse(bytes);
}

}  // namespace pkm::mcap
