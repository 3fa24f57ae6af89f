#include "mader_monitor/mcap.hpp"

#include <algorithm>
#include <array>
#include <ostream>

namespace mader::monitor {
namespace {

// Little-endian serialization into a byte string.
void u8(std::string* b, std::uint8_t v) { b->push_back(static_cast<char>(v)); }
template <typename T>
void le(std::string* b, T v) {
  for (std::size_t i = 0; i < sizeof(T); ++i) {
    b->push_back(static_cast<char>(static_cast<std::uint64_t>(v) >> (8 * i) & 0xFF));
  }
}
void str(std::string* b, const std::string& s) {
  le<std::uint32_t>(b, static_cast<std::uint32_t>(s.size()));
  b->append(s);
}
// <opcode><uint64 content length><content>
std::string record(McapOp op, const std::string& content) {
  std::string r;
  u8(&r, static_cast<std::uint8_t>(op));
  le<std::uint64_t>(&r, content.size());
  r.append(content);
  return r;
}

const std::array<std::uint32_t, 256>& crcTable() {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1U) ? 0xEDB88320U ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  return table;
}

}  // namespace

std::uint32_t crc32(const void* data, std::size_t size, std::uint32_t crc) {
  const auto& t = crcTable();
  const auto* p = static_cast<const unsigned char*>(data);
  std::uint32_t c = crc ^ 0xFFFFFFFFU;
  for (std::size_t i = 0; i < size; ++i) c = t[(c ^ p[i]) & 0xFFU] ^ (c >> 8);
  return c ^ 0xFFFFFFFFU;
}

const std::string& mcapMagic() {
  static const std::string m("\x89MCAP0\r\n", 8);
  return m;
}

McapWriter::McapWriter(std::ostream& out, const std::string& profile, const std::string& library)
    : out_(out) {
  put(mcapMagic());
  std::string h;
  str(&h, profile);
  str(&h, library);
  put(record(McapOp::kHeader, h));
}

void McapWriter::put(const std::string& bytes) {
  out_.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  offset_ += bytes.size();
}

bool McapWriter::good() const { return static_cast<bool>(out_); }

std::string McapWriter::schemaRecord(const Schema& s) {
  std::string c;
  le<std::uint16_t>(&c, s.id);
  str(&c, s.name);
  str(&c, s.encoding);
  str(&c, s.data);  // uint32 length-prefixed bytes
  return record(McapOp::kSchema, c);
}

std::string McapWriter::channelRecord(const Channel& ch) {
  std::string c;
  le<std::uint16_t>(&c, ch.id);
  le<std::uint16_t>(&c, ch.schema_id);
  str(&c, ch.topic);
  str(&c, ch.encoding);
  std::string map;
  for (const auto& [k, v] : ch.metadata) {
    str(&map, k);
    str(&map, v);
  }
  str(&c, map);  // Map<string, string>: uint32 byte length, then the entries
  return record(McapOp::kChannel, c);
}

std::uint16_t McapWriter::addSchema(const std::string& name, const std::string& encoding,
                                    const std::string& data, std::string* error) {
  if (finished_) {
    if (error) *error = "the writer is finished";
    return 0;
  }
  Schema s{static_cast<std::uint16_t>(schemas_.size() + 1), name, encoding, data};
  put(schemaRecord(s));
  schemas_.push_back(s);
  return s.id;
}

std::uint16_t McapWriter::addChannel(std::uint16_t schema_id, const std::string& topic,
                                     const std::string& message_encoding,
                                     const std::map<std::string, std::string>& metadata,
                                     std::string* error) {
  if (finished_) {
    if (error) *error = "the writer is finished";
    return 0;
  }
  if (schema_id > schemas_.size()) {
    if (error) *error = "channel " + topic + ": no schema " + std::to_string(schema_id);
    return 0;
  }
  Channel c{static_cast<std::uint16_t>(channels_.size() + 1), schema_id, topic, message_encoding,
            metadata};
  put(channelRecord(c));
  channels_.push_back(c);
  channel_counts_[c.id] = 0;
  return c.id;
}

std::string McapWriter::writeMessage(std::uint16_t channel_id, std::uint32_t sequence,
                                     std::uint64_t log_time, std::uint64_t publish_time,
                                     const std::string& data) {
  if (finished_) return "the writer is finished";
  if (channel_id == 0 || channel_id > channels_.size()) {
    return "no channel " + std::to_string(channel_id);
  }
  std::string c;
  le<std::uint16_t>(&c, channel_id);
  le<std::uint32_t>(&c, sequence);
  le<std::uint64_t>(&c, log_time);
  le<std::uint64_t>(&c, publish_time);
  c.append(data);  // the rest of the record, no length prefix
  put(record(McapOp::kMessage, c));
  if (message_count_ == 0) {
    start_time_ = end_time_ = log_time;
  } else {
    start_time_ = std::min(start_time_, log_time);
    end_time_ = std::max(end_time_, log_time);
  }
  ++message_count_;
  ++channel_counts_[channel_id];
  return good() ? "" : "write failed";
}

std::string McapWriter::finish() {
  if (finished_) return {};
  finished_ = true;
  std::string end;
  le<std::uint32_t>(&end, 0);  // data section CRC not computed
  put(record(McapOp::kDataEnd, end));

  // The summary, grouped by opcode, built in memory so that its CRC can be taken.
  const std::uint64_t summary_start = offset_;
  std::string summary;
  struct Group {
    McapOp op;
    std::uint64_t start, length;
  };
  std::vector<Group> groups;
  auto group = [&](McapOp op, const std::string& records) {
    if (records.empty()) return;
    groups.push_back({op, summary_start + summary.size(), records.size()});
    summary.append(records);
  };
  std::string s, c;
  for (const Schema& x : schemas_) s += schemaRecord(x);
  for (const Channel& x : channels_) c += channelRecord(x);
  group(McapOp::kSchema, s);
  group(McapOp::kChannel, c);
  std::string st;
  le<std::uint64_t>(&st, message_count_);
  le<std::uint16_t>(&st, static_cast<std::uint16_t>(schemas_.size()));
  le<std::uint32_t>(&st, static_cast<std::uint32_t>(channels_.size()));
  le<std::uint32_t>(&st, 0);  // attachments
  le<std::uint32_t>(&st, 0);  // metadata
  le<std::uint32_t>(&st, 0);  // chunks
  le<std::uint64_t>(&st, start_time_);
  le<std::uint64_t>(&st, end_time_);
  std::string counts;
  for (const auto& [id, n] : channel_counts_) {
    le<std::uint16_t>(&counts, id);
    le<std::uint64_t>(&counts, n);
  }
  str(&st, counts);  // Map<uint16, uint64>
  group(McapOp::kStatistics, record(McapOp::kStatistics, st));

  const std::uint64_t offsets_start = summary_start + summary.size();
  for (const Group& g : groups) {
    std::string o;
    u8(&o, static_cast<std::uint8_t>(g.op));
    le<std::uint64_t>(&o, g.start);
    le<std::uint64_t>(&o, g.length);
    summary += record(McapOp::kSummaryOffset, o);
  }
  // Footer: summary_start, summary_offset_start, and the CRC of everything from the summary's
  // start through summary_offset_start.
  std::string footer;
  u8(&footer, static_cast<std::uint8_t>(McapOp::kFooter));
  le<std::uint64_t>(&footer, 8 + 8 + 4);
  le<std::uint64_t>(&footer, summary_start);
  le<std::uint64_t>(&footer, offsets_start);
  std::uint32_t crc = crc32(summary.data(), summary.size());
  crc = crc32(footer.data(), footer.size(), crc);
  le<std::uint32_t>(&footer, crc);
  put(summary);
  put(footer);
  put(mcapMagic());
  out_.flush();
  return good() ? "" : "write failed";
}

}  // namespace mader::monitor
