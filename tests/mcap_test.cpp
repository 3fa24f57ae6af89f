// The MCAP writer: CRC-32 against its check value, and a small file parsed back byte by byte
// here (the reference reader, @mcap/core, reads the files of mader-plots in plots_integration):
// magic at both ends, the record sequence and lengths, every field of Header, Schema, Channel,
// Message and Statistics, the summary offsets pointing at their groups, the footer's offsets and
// its summary CRC; and the errors of misuse.
#include "mader_monitor/mcap.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

namespace mader::monitor {
namespace {

// A cursor over the bytes of a file, little endian.
struct Bytes {
  const std::string& b;
  size_t at = 0;
  std::uint64_t uint(int n) {
    std::uint64_t v = 0;
    for (int i = 0; i < n; ++i)
      v |= static_cast<std::uint64_t>(static_cast<unsigned char>(b.at(at + i))) << (8 * i);
    at += n;
    return v;
  }
  std::string str() {
    const size_t n = uint(4);
    std::string s = b.substr(at, n);
    at += n;
    return s;
  }
};

struct Record {
  size_t offset;  // of the opcode
  int op;
  std::string content;
};

std::vector<Record> records(const std::string& file, size_t begin, size_t end) {
  std::vector<Record> out;
  Bytes c{file, begin};
  while (c.at < end) {
    Record r;
    r.offset = c.at;
    r.op = static_cast<int>(c.uint(1));
    const size_t len = c.uint(8);
    r.content = file.substr(c.at, len);
    c.at += len;
    out.push_back(r);
  }
  EXPECT_EQ(c.at, end);
  return out;
}

TEST(Crc32, CheckValueAndIncremental) {
  const std::string s = "123456789";
  EXPECT_EQ(crc32(s.data(), s.size()), 0xCBF43926U);
  EXPECT_EQ(crc32(s.data() + 4, 5, crc32(s.data(), 4)), 0xCBF43926U);
  EXPECT_EQ(crc32(nullptr, 0), 0U);
}

TEST(McapWriter, FileLayoutFieldByField) {
  std::ostringstream os;
  McapWriter w(os, "", "lib");
  const std::uint16_t sid = w.addSchema("foxglove.SceneUpdate", "jsonschema", "{\"a\":1}");
  EXPECT_EQ(sid, 1);
  const std::uint16_t ch = w.addChannel(sid, "/scene", "json", {{"k", "v"}});
  const std::uint16_t ch2 = w.addChannel(sid, "/other", "json");
  EXPECT_EQ(ch, 1);
  EXPECT_EQ(ch2, 2);
  EXPECT_EQ(w.writeMessage(ch, 1, 50, 50, "{\"m\":1}"), "");
  EXPECT_EQ(w.writeMessage(ch, 2, 100, 90, "{\"m\":2}"), "");
  EXPECT_EQ(w.writeMessage(ch2, 1, 70, 70, "x"), "");
  EXPECT_EQ(w.finish(), "");
  EXPECT_EQ(w.messageCount(), 3u);
  const std::string f = os.str();
  EXPECT_EQ(w.bytesWritten(), f.size());
  ASSERT_GT(f.size(), 16u);
  EXPECT_EQ(f.substr(0, 8), std::string("\x89MCAP0\r\n", 8));
  EXPECT_EQ(f.substr(f.size() - 8), mcapMagic());

  const std::vector<Record> rs = records(f, 8, f.size() - 8);
  std::vector<int> ops;
  for (const Record& r : rs) ops.push_back(r.op);
  // Header, Schema, Channel x2, Message x3, Data End | Schema, Channel x2, Statistics |
  // Summary Offset x3 | Footer.
  EXPECT_EQ(ops, (std::vector<int>{0x01, 0x03, 0x04, 0x04, 0x05, 0x05, 0x05, 0x0F, 0x03, 0x04, 0x04,
                                   0x0B, 0x0E, 0x0E, 0x0E, 0x02}));
  ASSERT_EQ(rs.size(), 16u);
  {
    Bytes c{rs[0].content};
    EXPECT_EQ(c.str(), "");
    EXPECT_EQ(c.str(), "lib");
  }
  {
    Bytes c{rs[1].content};
    EXPECT_EQ(c.uint(2), 1u);
    EXPECT_EQ(c.str(), "foxglove.SceneUpdate");
    EXPECT_EQ(c.str(), "jsonschema");
    EXPECT_EQ(c.str(), "{\"a\":1}");
    EXPECT_EQ(c.at, rs[1].content.size());
  }
  {
    Bytes c{rs[2].content};
    EXPECT_EQ(c.uint(2), 1u);
    EXPECT_EQ(c.uint(2), 1u);
    EXPECT_EQ(c.str(), "/scene");
    EXPECT_EQ(c.str(), "json");
    EXPECT_EQ(c.uint(4), 4u + 1 + 4 + 1);  // the map's byte length
    EXPECT_EQ(c.str(), "k");
    EXPECT_EQ(c.str(), "v");
    EXPECT_EQ(c.at, rs[2].content.size());
  }
  {
    Bytes c{rs[5].content};
    EXPECT_EQ(c.uint(2), 1u);    // channel
    EXPECT_EQ(c.uint(4), 2u);    // sequence
    EXPECT_EQ(c.uint(8), 100u);  // log time
    EXPECT_EQ(c.uint(8), 90u);   // publish time
    EXPECT_EQ(rs[5].content.substr(c.at), "{\"m\":2}");
  }
  EXPECT_EQ(rs[7].content, std::string(4, '\0'));  // Data End, no data CRC
  // The summary repeats the schema and channel records.
  EXPECT_EQ(rs[8].content, rs[1].content);
  EXPECT_EQ(rs[9].content, rs[2].content);
  EXPECT_EQ(rs[10].content, rs[3].content);
  {
    Bytes c{rs[11].content};
    EXPECT_EQ(c.uint(8), 3u);    // messages
    EXPECT_EQ(c.uint(2), 1u);    // schemas
    EXPECT_EQ(c.uint(4), 2u);    // channels
    EXPECT_EQ(c.uint(4), 0u);    // attachments
    EXPECT_EQ(c.uint(4), 0u);    // metadata
    EXPECT_EQ(c.uint(4), 0u);    // chunks
    EXPECT_EQ(c.uint(8), 50u);   // start
    EXPECT_EQ(c.uint(8), 100u);  // end
    EXPECT_EQ(c.uint(4), 2u * (2 + 8));
    EXPECT_EQ(c.uint(2), 1u);
    EXPECT_EQ(c.uint(8), 2u);
    EXPECT_EQ(c.uint(2), 2u);
    EXPECT_EQ(c.uint(8), 1u);
    EXPECT_EQ(c.at, rs[11].content.size());
  }
  // Summary offsets: each group's opcode, start and length.
  const size_t summary_start = rs[8].offset;
  const struct {
    int op;
    size_t first, last;
  } groups[] = {{0x03, 8, 8}, {0x04, 9, 10}, {0x0B, 11, 11}};
  for (int g = 0; g < 3; ++g) {
    Bytes c{rs[12 + g].content};
    EXPECT_EQ(static_cast<int>(c.uint(1)), groups[g].op);
    EXPECT_EQ(c.uint(8), rs[groups[g].first].offset);
    EXPECT_EQ(c.uint(8), rs[groups[g].last + 1].offset - rs[groups[g].first].offset);
  }
  // Footer: the offsets, and the CRC from the summary's start through summary_offset_start.
  Bytes c{rs[15].content};
  EXPECT_EQ(c.uint(8), summary_start);
  EXPECT_EQ(c.uint(8), rs[12].offset);
  const size_t crc_end = rs[15].offset + 1 + 8 + 16;
  EXPECT_EQ(c.uint(4), crc32(f.data() + summary_start, crc_end - summary_start));
}

TEST(McapWriter, MisuseIsAnError) {
  std::ostringstream os;
  McapWriter w(os, "", "lib");
  std::string e;
  EXPECT_EQ(w.addChannel(3, "/x", "json", {}, &e), 0);
  EXPECT_EQ(e, "channel /x: no schema 3");
  EXPECT_EQ(w.writeMessage(1, 0, 0, 0, "x"), "no channel 1");
  EXPECT_EQ(w.writeMessage(0, 0, 0, 0, "x"), "no channel 0");
  const std::uint16_t ch = w.addChannel(0, "/raw", "json");  // schema 0: none
  EXPECT_EQ(ch, 1);
  EXPECT_EQ(w.finish(), "");
  EXPECT_TRUE(w.finished());
  const size_t size = os.str().size();
  EXPECT_EQ(w.finish(), "");  // once
  EXPECT_EQ(os.str().size(), size);
  EXPECT_EQ(w.writeMessage(ch, 0, 0, 0, "x"), "the writer is finished");
  EXPECT_EQ(w.addSchema("a", "b", "c", &e), 0);
  EXPECT_EQ(e, "the writer is finished");
  // No messages: the statistics' times are 0.
  const std::string f = os.str();
  const std::vector<Record> rs = records(f, 8, f.size() - 8);
  for (const Record& r : rs) {
    if (r.op != 0x0B) continue;
    Bytes c{r.content};
    EXPECT_EQ(c.uint(8), 0u);
  }
}

TEST(McapWriter, AFailingStreamIsReported) {
  std::ostringstream os;
  McapWriter w(os, "", "lib");
  const std::uint16_t s = w.addSchema("a", "jsonschema", "{}");
  const std::uint16_t ch = w.addChannel(s, "/a", "json");
  os.setstate(std::ios::badbit);
  EXPECT_EQ(w.writeMessage(ch, 1, 1, 1, "{}"), "write failed");
  EXPECT_EQ(w.finish(), "write failed");
}

}  // namespace
}  // namespace mader::monitor
