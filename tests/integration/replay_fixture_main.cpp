// replay_fixture DIR T...: writes the synthetic robust-mode run log of tests/replay_fixture.hpp
// to DIR/run.jsonl (no DDS) and prints, for each time T, where its agents are then (the
// fixture's closed form), one line each: "agent ID T x y z". For
// tests/integration/replay_browser.sh.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "replay_fixture.hpp"

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: replay_fixture DIR T...\n");
    return 2;
  }
  const std::string path = std::string(argv[1]) + "/run.jsonl";
  std::ofstream f(path);
  mader::test::writeReplayFixture(f, /*robust=*/true);
  f.close();
  if (!f) {
    std::fprintf(stderr, "replay_fixture: cannot write %s\n", path.c_str());
    return 1;
  }
  for (int a = 2; a < argc; ++a) {
    char* end = nullptr;
    const double t = std::strtod(argv[a], &end);
    if (end == argv[a] || *end != '\0') {
      std::fprintf(stderr, "replay_fixture: '%s' is not a time\n", argv[a]);
      return 2;
    }
    for (int i = 0; i < 3; ++i) {
      const mader::Vec3 p = mader::test::replayFixturePosition(i, t);
      std::printf("agent %d %.17g %.17g %.17g %.17g\n", i, t, p.x(), p.y(), p.z());
    }
  }
  return 0;
}
