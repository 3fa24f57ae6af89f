// A small MCAP writer (the MCAP format, major version 0): magic, Header, Schema, Channel and
// Message records in the data section, unchunked; then Data End, a summary section (the Schema
// and Channel records again, and one Statistics record), one Summary Offset record per summary
// group, the Footer with the CRC-32 of the summary, and the closing magic. Integers are little
// endian; strings are a uint32 byte length and their bytes. Pure: writes to a stream it does not
// own, no clock, no threads.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <map>
#include <string>
#include <vector>

namespace mader::monitor {

// CRC-32 (IEEE 802.3, reflected, polynomial 0xEDB88320, initial and final xor 0xFFFFFFFF) of
// data, continuing from crc (0 for a fresh one): crc32("123456789") = 0xCBF43926.
std::uint32_t crc32(const void* data, std::size_t size, std::uint32_t crc = 0);

// The record opcodes the writer uses.
enum class McapOp : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kStatistics = 0x0B,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

// The 8 magic bytes at both ends of a file: 0x89 'M' 'C' 'A' 'P' '0' '\r' '\n'.
const std::string& mcapMagic();

class McapWriter {
 public:
  // Writes the magic and the Header record (profile may be empty; library names the writer).
  McapWriter(std::ostream& out, const std::string& profile, const std::string& library);

  // A schema: name (e.g. "foxglove.SceneUpdate"), encoding (e.g. "jsonschema") and its text.
  // Returns its id (1, 2, ...); 0 with *error set when the writer is finished.
  std::uint16_t addSchema(const std::string& name, const std::string& encoding,
                          const std::string& data, std::string* error = nullptr);
  // A channel on a topic, its messages in message_encoding (e.g. "json"), with the schema of
  // schema_id (an id from addSchema, or 0: none). Returns its id (1, 2, ...); 0 with *error set
  // for an unknown schema or a finished writer.
  std::uint16_t addChannel(std::uint16_t schema_id, const std::string& topic,
                           const std::string& message_encoding,
                           const std::map<std::string, std::string>& metadata = {},
                           std::string* error = nullptr);
  // One message on a channel; times in ns. Empty on success, else why it was not written (an
  // unknown channel, a finished writer).
  std::string writeMessage(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time,
                           std::uint64_t publish_time, const std::string& data);
  // Writes Data End, the summary, the summary offsets, the Footer and the closing magic. Once;
  // later calls do nothing. Empty on success, else the stream's failure.
  std::string finish();

  bool finished() const { return finished_; }
  bool good() const;
  std::uint64_t bytesWritten() const { return offset_; }
  std::uint64_t messageCount() const { return message_count_; }

 private:
  struct Schema {
    std::uint16_t id;
    std::string name, encoding, data;
  };
  struct Channel {
    std::uint16_t id, schema_id;
    std::string topic, encoding;
    std::map<std::string, std::string> metadata;
  };
  void put(const std::string& bytes);
  static std::string schemaRecord(const Schema& s);
  static std::string channelRecord(const Channel& c);

  std::ostream& out_;
  std::uint64_t offset_ = 0;
  bool finished_ = false;
  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  std::map<std::uint16_t, std::uint64_t> channel_counts_;
  std::uint64_t message_count_ = 0;
  std::uint64_t start_time_ = 0, end_time_ = 0;
};

}  // namespace mader::monitor
