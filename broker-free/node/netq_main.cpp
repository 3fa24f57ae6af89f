// mader-netq: OS-level faults for one network namespace (docs/faults-design.md: this kernel has
// no netem). An iptables NFQUEUE rule hands the namespace's incoming packets from other agents
// to this program, which holds each one for the fault shim's delay (and jitter) before it
// accepts it, drops it with the shim's loss probability, and drops everything from the other
// side of a partition during its window. Run inside the namespace (ip netns exec), as root.
//   mader-netq --queue N [--fault SPEC] [--seed S] [--id K] [--partition IDS@T0-T1]...
//              [--epoch E] [--rate R] [--subnet A.B.C]
// The sender's agent id is read from its IPv4 source address A.B.C.(id + 1) (the launcher's
// addressing); packets from other addresses are accepted at once. Counters go to stderr at exit.
#include <arpa/inet.h>
#include <libnetfilter_queue/libnetfilter_queue.h>
#include <linux/netfilter.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>

#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include "mader_cli/cli.hpp"
#include "mader_sim/clock.hpp"
#include "mader_sim/fault_shim.hpp"
#include "mader_cli/stop.hpp"

namespace {
namespace sim = mader::sim;

std::atomic<bool>& g_running = mader::cli::stopFlag();

struct Context {
  mader::sim::FaultShim* shim = nullptr;
  mader::sim::DelayQueue<uint32_t>* held = nullptr;
  const mader::sim::SimClock* clock = nullptr;
  std::vector<mader::sim::Partition> partitions;
  int own_id = -1;
  uint32_t subnet = 0;  // A.B.C as the top 24 bits
  long accepted_now = 0, delayed = 0, dropped = 0, cut = 0, other = 0;
};

int onPacket(nfq_q_handle* qh, nfgenmsg*, nfq_data* nfa, void* data) {
  auto* c = static_cast<Context*>(data);
  nfqnl_msg_packet_hdr* ph = nfq_get_msg_packet_hdr(nfa);
  if (ph == nullptr) return 0;
  const uint32_t id = ntohl(ph->packet_id);
  unsigned char* payload = nullptr;
  const int len = nfq_get_payload(nfa, &payload);
  int sender = -1;
  if (len >= 20 && (payload[0] >> 4) == 4) {
    uint32_t src;
    std::memcpy(&src, payload + 12, 4);
    src = ntohl(src);
    if ((src >> 8) == c->subnet && (src & 0xff) >= 1) sender = static_cast<int>(src & 0xff) - 1;
  }
  if (sender < 0 || sender == c->own_id) {
    ++c->other;
    return nfq_set_verdict(qh, id, NF_ACCEPT, 0, nullptr);
  }
  const double now = c->clock->now();
  for (const auto& p : c->partitions) {
    if (p.cuts(sender, c->own_id, now)) {
      ++c->cut;
      return nfq_set_verdict(qh, id, NF_DROP, 0, nullptr);
    }
  }
  const std::vector<double> times = c->shim->schedule(now);
  if (times.empty()) {
    ++c->dropped;
    return nfq_set_verdict(qh, id, NF_DROP, 0, nullptr);
  }
  // A packet has one verdict: a duplicate copy cannot be made here; the first copy counts.
  if (times.front() <= now) {
    ++c->accepted_now;
    return nfq_set_verdict(qh, id, NF_ACCEPT, 0, nullptr);
  }
  ++c->delayed;
  c->held->push(times.front(), id);
  return 0;
}


struct Options {
  int queue = -1;
  sim::FaultSpec spec;
  uint64_t seed = 1;
  double epoch = 0.0, rate = 1.0;
  int own_id = -1;
  std::vector<sim::Partition> partitions;
  uint32_t subnet = 0;  // A.B.C as the top 24 bits
};

// -1 when the program goes on, else its exit status (0 after --help, 2 after a bad command line).
int parseOptions(int argc, char** argv, Options* o) {
  std::string subnet = "10.201.1";
  std::vector<std::string> partitions;
  CLI::App app{
      "Holds, drops or passes the packets an NFQUEUE rule hands it (OS-level faults in a\n"
      "network namespace; run inside it, as root).",
      "mader-netq"};
  mader::cli::addInteger(app, "--queue", &o->queue, "NFQUEUE number, in [0, 65535]")
      ->required()
      ->default_str("");
  std::string fault;
  app.add_option("--fault", fault, "the fault shim's spec (delay, jitter, loss ...)")
      ->type_name("SPEC")
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  mader::cli::addInteger(app, "--seed", &o->seed, "random seed");
  mader::cli::addInteger(app, "--id", &o->own_id, "this namespace's agent id");
  app.add_option("--partition", partitions,
                 "IDS@T0-T1: cut IDS off from the others in [T0, T1] s (repeatable)")
      ->type_name("IDS@T0-T1")
      ->allow_extra_args(false);  // one value per --partition
  mader::cli::addNumber(app, "--epoch", &o->epoch, "simulation time 0 (unix s; 0: now)");
  mader::cli::addNumber(app, "--rate", &o->rate, "simulation seconds per second");
  app.add_option("--subnet", subnet, "the agents' addresses are A.B.C.(id + 1)")
      ->type_name("A.B.C")
      ->capture_default_str()
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  if (const int rc = mader::cli::parse(app, argc, argv); rc >= 0) return rc;
  if (const std::string e = sim::parseFaultSpec(fault, &o->spec); !e.empty()) {
    return mader::cli::usageError(app, "--fault: " + e);
  }
  for (const std::string& text : partitions) {
    sim::Partition p;
    if (const std::string e = sim::parsePartition(text, &p); !e.empty()) {
      return mader::cli::usageError(app, "--partition: " + e);
    }
    o->partitions.push_back(p);
  }
  if (o->queue < 0 || o->queue > 65535)
    return mader::cli::usageError(app, "--queue must be in [0, 65535]");
  in_addr a{};
  if (inet_pton(AF_INET, (subnet + ".0").c_str(), &a) != 1) {
    return mader::cli::usageError(app, "--subnet: expected A.B.C, got '" + subnet + "'");
  }
  o->subnet = ntohl(a.s_addr) >> 8;
  if (const std::string e = sim::resolveClock(&o->epoch, o->rate); !e.empty()) {
    return mader::cli::usageError(app, e);
  }
  return -1;
}

// The verdicts until stopped: held packets released when due, new ones handed to onPacket;
// returns the count of kernel overruns. Whatever is still held at the end goes through.
long serve(nfq_handle* h, nfq_q_handle* qh, const sim::SimClock& clock, double rate,
           sim::DelayQueue<uint32_t>* held) {
  const int fd = nfq_fd(h);
  int rcvbuf = 8 << 20;
  setsockopt(fd, SOL_SOCKET, SO_RCVBUFFORCE, &rcvbuf, sizeof(rcvbuf));
  std::cout << "ready" << std::endl;  // the launcher waits for this before it starts agents
  std::vector<char> buf(1 << 16);
  long overruns = 0;
  while (g_running) {
    const double now = clock.now();
    held->popReady(now, [&](uint32_t id) { nfq_set_verdict(qh, id, NF_ACCEPT, 0, nullptr); });
    const double wait_s = std::min(0.05, (held->nextRelease() - clock.now()) / rate);
    pollfd p{fd, POLLIN, 0};
    const int n = poll(&p, 1, std::max(0, static_cast<int>(std::ceil(wait_s * 1000.0))));
    if (n <= 0) continue;
    const ssize_t rv = recv(fd, buf.data(), buf.size(), MSG_DONTWAIT);
    if (rv < 0) {
      if (errno == ENOBUFS) ++overruns;  // the kernel dropped verdict requests: counted
      continue;
    }
    nfq_handle_packet(h, buf.data(), static_cast<int>(rv));
  }
  // Whatever is still held goes through now: the namespace is being torn down anyway.
  held->popReady(INFINITY, [&](uint32_t id) { nfq_set_verdict(qh, id, NF_ACCEPT, 0, nullptr); });
  return overruns;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (const int rc = parseOptions(argc, argv, &o); rc >= 0) return rc;
  mader::cli::stopOnSignals();
  const sim::SimClock clock(o.epoch, o.rate);
  sim::FaultShim shim(o.spec, sim::deriveSeed(o.seed, static_cast<uint64_t>(o.own_id + 1), 7));
  sim::DelayQueue<uint32_t> held;
  Context ctx;
  ctx.shim = &shim;
  ctx.held = &held;
  ctx.clock = &clock;
  ctx.partitions = o.partitions;
  ctx.own_id = o.own_id;
  ctx.subnet = o.subnet;

  nfq_handle* h = nfq_open();
  if (h == nullptr) {
    std::cerr << "mader-netq: nfq_open failed (root and the nfnetlink_queue module are needed)\n";
    return 1;
  }
  nfq_q_handle* qh = nfq_create_queue(h, static_cast<uint16_t>(o.queue), &onPacket, &ctx);
  if (qh == nullptr || nfq_set_mode(qh, NFQNL_COPY_PACKET, 64) < 0) {
    std::cerr << "mader-netq: cannot bind queue " << o.queue << ": " << std::strerror(errno) << "\n";
    nfq_close(h);
    return 1;
  }
  nfq_set_queue_maxlen(qh, 20000);
  const long overruns = serve(h, qh, clock, o.rate, &held);
  nfq_destroy_queue(qh);
  nfq_close(h);
  std::cerr << "mader-netq " << ctx.own_id << ": accepted_now=" << ctx.accepted_now
            << " delayed=" << ctx.delayed << " dropped=" << ctx.dropped << " cut=" << ctx.cut
            << " other=" << ctx.other << " overruns=" << overruns << " " << shim.summary() << "\n";
  return 0;
}
