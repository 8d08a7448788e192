#pragma once
// An MCAP file reader that validates the whole file before anything uses it: magic at both
// ends, every record's length, the Header, the data section (records, chunks and their CRCs,
// messages on known channels, the Data End CRC), the summary (its CRC, schemas and channels
// equal to the data section's, statistics, chunk indexes and message indexes pointing where
// the messages are). Uncompressed chunks only (what pkm record writes).

#include <string>
#include <vector>

#include "pkm/mcap/records.hpp"

namespace pkm::mcap {

struct File {
  Header header;
  std::vector<Schema> schemas;
  std::vector<Channel> channels;
  std::vector<Message> messages;  ///< in file order (pkm record: receive order)
  Statistics statistics;
  std::size_t chunk_count = 0;

  const Channel* channel(std::uint16_t id) const;
  const Schema* schema(std::uint16_t id) const;
};

/// Reads and validates `path`; throws McapError with one line (without the path) naming what
/// is wrong: "not an MCAP file (no magic)", "truncated: ...", "chunk at byte N: CRC mismatch".
File readFile(const std::string& path);
/// The same for bytes in memory.
File parse(const std::vector<std::uint8_t>& bytes);

}  // namespace pkm::mcap
