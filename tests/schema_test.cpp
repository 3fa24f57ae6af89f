// The scenario schema's machinery (scenario/src/schema.hpp) on a table of its own: ranges and
// their text, reading with required fields, ranges, choices and integer limits (errors with
// the path and the line), checking structs, writing through YAML::Emitter and reading back,
// and the markdown rows.
#include "../scenario/src/schema.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

namespace mader::scenario::schema {
namespace {

struct Thing {
  std::string kind = "box";
  std::string label;
  int count = 2;
  unsigned seed = 1;
  double size = 0.5;
  Vec3 where = Vec3::Zero();
};

const Table<Thing>& thingTable() {
  static const Table<Thing> t = {
      field("kind", &Thing::kind, "", "what it is").oneOf({"box", "ball"}),
      field("label", &Thing::label, "", "a name").nonEmpty(),
      field("count", &Thing::count, "", "how many").in(Range::closed(1, 10)),
      field("seed", &Thing::seed, "", "random seed"),
      field("size", &Thing::size, "m", "edge").in(Range::positive()),
      field("where", &Thing::where, "m", "centre").required(),
  };
  return t;
}

// Reads `text` (a map) into *out; returns the error ("" on success).
std::string readThing(const std::string& text, Thing* out) {
  const YAML::Node root = YAML::Load(text);
  Reader r;
  Map m;
  if (!m.open(r, Value{root, lineOf(root), "thing"}) || !m.allow(r, keysOf(thingTable())) ||
      !read(r, m, thingTable(), out)) {
    return r.error;
  }
  return {};
}

void expectError(const std::string& text, std::initializer_list<const char*> needles) {
  Thing t;
  const std::string e = readThing(text, &t);
  ASSERT_NE(e, "") << text;
  for (const char* n : needles) EXPECT_NE(e.find(n), std::string::npos) << e << "\nwant: " << n;
}

TEST(SchemaRange, ContainsAndText) {
  EXPECT_TRUE(Range::positive().contains(1e-300));
  EXPECT_FALSE(Range::positive().contains(0.0));
  EXPECT_FALSE(Range::positive().contains(std::nan("")));
  EXPECT_EQ(Range::positive().text(), "> 0");
  EXPECT_TRUE(Range::atLeast(0).contains(0.0));
  EXPECT_EQ(Range::atLeast(0).text(), ">= 0");
  EXPECT_TRUE(Range::closed(0.01, 10).contains(10.0));
  EXPECT_FALSE(Range::closed(0.01, 10).contains(10.000001));
  EXPECT_EQ(Range::closed(0.01, 10).text(), "in [0.01, 10]");
  EXPECT_FALSE(Range::nonZero().contains(0.0));
  EXPECT_TRUE(Range::nonZero().contains(-1.0));
  EXPECT_EQ(Range::nonZero().text(), "!= 0");
  EXPECT_EQ(Range::any().text(), "");
}

TEST(SchemaRead, PresentFieldsAreReadAndAbsentOnesKeepTheirValue) {
  Thing t;
  t.size = 3.0;
  ASSERT_EQ(readThing("{kind: ball, label: x, count: 10, seed: 4294967295, where: [1, 2, 3]}", &t),
            "");
  EXPECT_EQ(t.kind, "ball");
  EXPECT_EQ(t.label, "x");
  EXPECT_EQ(t.count, 10);
  EXPECT_EQ(t.seed, 4294967295u);
  EXPECT_EQ(t.size, 3.0);  // absent: untouched
  EXPECT_EQ(t.where, Vec3(1, 2, 3));
}

TEST(SchemaRead, ErrorsNameThePathAndLine) {
  expectError("{size: 1}", {"thing.where", "missing"});
  expectError("where: [0, 0, 0]\nkind: cube\n", {"thing.kind (line 2)", "box or ball", "cube"});
  expectError("where: [0, 0, 0]\nlabel: \"\"\n", {"thing.label (line 2)", "not be empty"});
  expectError("where: [0, 0, 0]\ncount: 11\n", {"thing.count (line 2)", "in [1, 10]", "11"});
  expectError("where: [0, 0, 0]\ncount: 0x3\n", {"thing.count", "integer"});
  expectError("where: [0, 0, 0]\nseed: -1\n", {"thing.seed", "in [0, 4294967295]"});
  expectError("where: [0, 0, 0]\nseed: 4294967296\n", {"thing.seed", "4294967296"});
  expectError("where: [0, 0, 0]\nsize: 0\n", {"thing.size (line 2)", "> 0", "got 0"});
  expectError("where: [0, 0, 0]\nsize: \"1\"\n", {"thing.size", "number", "string"});
  expectError("where: [0, 0]\n", {"thing.where (line 1)", "3 numbers"});
  expectError("where: [0, 0, 0]\nwhat: 1\n", {"thing.what (line 2)", "unknown key",
                                              "kind, label, count, seed, size, where"});
}

TEST(SchemaCheck, StructValuesAgainstTheTable) {
  Thing t;
  EXPECT_EQ(check(thingTable(), t), "");
  t.count = 0;
  EXPECT_EQ(check(thingTable(), t), "count must be in [1, 10] (got 0)");
  t = Thing{};
  t.size = -1.0;
  EXPECT_EQ(check(thingTable(), t), "size must be finite and > 0 (got -1)");
  t = Thing{};
  t.where.y() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(check(thingTable(), t), "where must be finite on every axis (got [0, inf, 0])");
  t = Thing{};
  t.kind = "cube";
  EXPECT_EQ(check(thingTable(), t), "kind must be box or ball (got 'cube')");
  t = Thing{};
  t.label = "";  // empty is absent for a nonempty field: fine in a struct
  EXPECT_EQ(check(thingTable(), t), "");
}

TEST(SchemaWrite, EmitsEveryFieldAndReadsBack) {
  Thing t;
  t.kind = "ball";
  t.label = "a: \"b\"";
  t.count = 7;
  t.seed = 4000000000u;
  t.size = 0.1 + 0.2;  // not a short decimal: the shortest exact form is written
  t.where = Vec3(-1e-300, 2.5, 1.0 / 3.0);
  YAML::Emitter out;
  out << YAML::BeginMap;
  write(out, thingTable(), t);
  out << YAML::EndMap;
  const std::string text = out.c_str();
  EXPECT_NE(text.find("size: 0.30000000000000004"), std::string::npos) << text;
  EXPECT_NE(text.find("kind: ball"), std::string::npos) << text;  // choices are plain
  Thing back;
  back.count = 1;
  ASSERT_EQ(readThing(text, &back), "") << text;
  EXPECT_EQ(back.kind, t.kind);
  EXPECT_EQ(back.label, t.label);
  EXPECT_EQ(back.count, t.count);
  EXPECT_EQ(back.seed, t.seed);
  EXPECT_EQ(back.size, t.size);
  EXPECT_EQ(back.where, t.where);

  // An empty nonempty field is left out (it means absent).
  Thing u;
  u.where = Vec3(1, 1, 1);
  YAML::Emitter out2;
  out2 << YAML::BeginMap;
  write(out2, thingTable(), u);
  out2 << YAML::EndMap;
  EXPECT_EQ(std::string(out2.c_str()).find("label"), std::string::npos) << out2.c_str();
}

TEST(SchemaDescribe, OneRowPerField) {
  std::string md;
  describe(thingTable(), "thing.", &md);
  EXPECT_NE(md.find("| `thing.kind` | name | `box`, `ball` | `box` | what it is |\n"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| `thing.label` | string | not empty | none | a name |\n"), std::string::npos)
      << md;
  EXPECT_NE(md.find("| `thing.count` | integer | in [1, 10] | 2 | how many |\n"), std::string::npos)
      << md;
  EXPECT_NE(md.find("| `thing.size` | number, m | > 0 | 0.5 | edge |\n"), std::string::npos) << md;
  EXPECT_NE(md.find("| `thing.where` | [x, y, z], m |  | required | centre |\n"), std::string::npos)
      << md;
  std::string over;
  describe(thingTable(), "", &over, "from elsewhere", "note: ");
  EXPECT_NE(over.find("| `size` | number, m | > 0 | from elsewhere | note: edge |"),
            std::string::npos)
      << over;
}

// The same table as settings given as text (flags, a program's configuration keys): typed
// fields by the strict parsers, a field of its own parser (TextSlot), and YAML values as text.
struct Knobs {
  int count = 1;
  unsigned seed = 0;
  double size = 0.0;
  Vec3 where = Vec3::Zero();
  std::vector<std::string> tags;
};

const Table<Knobs>& knobTable() {
  static const Table<Knobs> t = {
      field("count", &Knobs::count, "", "how many"),
      field("seed", &Knobs::seed, "", "random seed"),
      field("size", &Knobs::size, "m", "edge"),
      field("where", &Knobs::where, "m", "centre"),
      textField<Knobs>(
          "tag_name", "a tag (repeatable)",
          [](const std::string& x, Knobs* k) -> std::string {
            if (x.empty()) return "expected a tag";
            k->tags.push_back(x);
            return {};
          },
          "TAG", Form::kRepeated),
  };
  return t;
}

// The values of the typed fields, as set below.
void expectKnobs(const Knobs& k) {
  EXPECT_EQ(k.count, 7);
  EXPECT_EQ(k.seed, 4294967295u);
  EXPECT_EQ(k.size, 0.25);
  EXPECT_EQ(k.where, Vec3(1, 2, 3));
}

TEST(SchemaText, SetsTypedAndOwnParsedFieldsFromText) {
  Knobs k;
  const Table<Knobs>& t = knobTable();
  const std::vector<std::pair<const char*, const char*>> good = {
      {"count", "7"}, {"seed", "4294967295"}, {"size", "0.25"}, {"where", "1,2,3"}, {"tag_name", "a"}};
  for (const auto& [key, text] : good) EXPECT_EQ(setText(*find(t, key), text, &k), "") << key;
  expectKnobs(k);
  EXPECT_EQ(k.tags, std::vector<std::string>{"a"});
  // Errors leave the value untouched.
  const std::vector<std::pair<const char*, const char*>> bad = {
      {"count", "3abc"}, {"seed", "-1"}, {"size", "nan"}, {"where", "1,2"}};
  for (const auto& [key, text] : bad) EXPECT_NE(setText(*find(t, key), text, &k), "") << key;
  EXPECT_EQ(setText(*find(t, "tag_name"), "", &k), "expected a tag");
  expectKnobs(k);
  EXPECT_EQ(find(t, "nothing"), nullptr);
}

TEST(SchemaText, FlagsAndTheirTypes) {
  const Table<Knobs>& t = knobTable();
  EXPECT_EQ(flagOf(*find(t, "tag_name")), "--tag-name");
  EXPECT_EQ(flagTypeOf(*find(t, "count")), "INT");
  EXPECT_EQ(flagTypeOf(*find(t, "seed")), "INT");
  EXPECT_EQ(flagTypeOf(*find(t, "size")), "NUMBER");
  EXPECT_EQ(flagTypeOf(*find(t, "where")), "X,Y,Z");
  EXPECT_EQ(flagTypeOf(*find(t, "tag_name")), "TAG");
  CLI::App app{"knobs", "knobs"};
  std::vector<std::vector<std::string>> given;
  addFlags(app, t, &given);
  const char* argv[] = {"knobs", "--count", "1", "--count", "2", "--tag-name", "a", "--tag-name", "b"};
  app.parse(9, argv);
  ASSERT_EQ(given.size(), t.size());
  EXPECT_EQ(given[0], std::vector<std::string>{"2"});  // a value flag keeps its last
  EXPECT_EQ(given[4], (std::vector<std::string>{"a", "b"}));  // a repeated one all
  EXPECT_TRUE(given[1].empty());
}

TEST(SchemaText, YamlValuesAsText) {
  std::vector<std::string> texts;
  EXPECT_EQ(yamlTexts(YAML::Load("[1, 2, 3]"), Form::kValue, &texts), "");
  EXPECT_EQ(texts, std::vector<std::string>{"1,2,3"});
  EXPECT_EQ(yamlTexts(YAML::Load("[a, b]"), Form::kRepeated, &texts), "");
  EXPECT_EQ(texts, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(yamlTexts(YAML::Load("x"), Form::kValue, &texts), "");
  EXPECT_EQ(texts, std::vector<std::string>{"x"});
  EXPECT_EQ(yamlTexts(YAML::Load("{x: 1}"), Form::kValue, &texts),
            "expected a value or a list of values");
  EXPECT_EQ(yamlTexts(YAML::Load("[[1]]"), Form::kValue, &texts), "expected a list of plain values");
  // In a YAML map, a field of its own parser reads the same texts, errors at the key's line.
  Knobs k;
  Reader r;
  Map m;
  ASSERT_TRUE(m.open(r, Value{YAML::Load("tag_name: [a, b]\n"), 1, "knobs"}));
  ASSERT_TRUE(read(r, m, knobTable(), &k)) << r.error;
  EXPECT_EQ(k.tags, (std::vector<std::string>{"a", "b"}));
  Reader bad;
  Map m2;
  ASSERT_TRUE(m2.open(bad, Value{YAML::Load("count: 1\ntag_name: \"\"\n"), 1, "knobs"}));
  EXPECT_FALSE(read(bad, m2, knobTable(), &k));
  EXPECT_EQ(bad.error, "knobs.tag_name (line 2): expected a tag");
}

}  // namespace
}  // namespace mader::scenario::schema
