// The DDS layer's security settings (broker-free/dds.hpp, docs/security.md): what a secure
// participant is given, and the errors when its credentials are missing. The secure runs
// themselves are tested end to end (tests/integration/secure_runs.sh).
#include "mader_dds/dds.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>

namespace mader {
namespace {

std::string prop(const dds::Qos& q, const char* name) {
  char* v = nullptr;
  if (!dds_qget_prop(q.get(), name, &v)) return "<unset>";
  std::string s(v);
  dds_free(v);
  return s;
}

TEST(Dds, PlainByDefault) {
  dds::Security s;
  EXPECT_FALSE(s.enabled());
  EXPECT_EQ(s.validate(), "");
}

TEST(Dds, SecurityPropertiesNameTheIdentitysFilesAndThePlugins) {
  dds::Security s{"/creds", "agent7", "/plugins"};
  dds::Qos q;
  dds::setSecurityQos(s, &q);
  EXPECT_EQ(prop(q, "dds.sec.auth.identity_ca"), "file:/creds/ca.pem");
  EXPECT_EQ(prop(q, "dds.sec.auth.identity_certificate"), "file:/creds/agent7/cert.pem");
  EXPECT_EQ(prop(q, "dds.sec.auth.private_key"), "file:/creds/agent7/key.pem");
  EXPECT_EQ(prop(q, "dds.sec.access.permissions"), "file:/creds/agent7/permissions.p7s");
  EXPECT_EQ(prop(q, "dds.sec.access.governance"), "file:/creds/governance.p7s");
  EXPECT_EQ(prop(q, "dds.sec.access.permissions_ca"), "file:/creds/ca.pem");
  EXPECT_EQ(prop(q, "dds.sec.auth.library.path"), "/plugins/libdds_security_auth.so");
  EXPECT_EQ(prop(q, "dds.sec.access.library.path"), "/plugins/libdds_security_ac.so");
  EXPECT_EQ(prop(q, "dds.sec.crypto.library.path"), "/plugins/libdds_security_crypto.so");
  EXPECT_EQ(prop(q, "dds.sec.crypto.library.init"), "init_crypto");
}

TEST(Dds, TheBuildFoundThePlugins) {
  const std::string dir = MADER_DDS_SECURITY_PLUGIN_DIR;
  ASSERT_FALSE(dir.empty());
  for (const char* lib : {"auth", "ac", "crypto"})
    EXPECT_TRUE(std::ifstream(dir + "/libdds_security_" + std::string(lib) + ".so").good()) << lib;
}

TEST(Dds, MissingCredentialsAreAClearErrorNotACrash) {
  char tmpl[] = "/tmp/mader-dds-test.XXXXXX";
  ASSERT_NE(mkdtemp(tmpl), nullptr);
  const std::string dir = tmpl;
  dds::Security s{dir, "agent3"};
  EXPECT_NE(s.validate().find("cannot read " + dir + "/ca.pem"), std::string::npos) << s.validate();
  for (const char* f : {"/ca.pem", "/governance.p7s"}) std::ofstream(dir + f) << "x";
  EXPECT_NE(s.validate().find(dir + "/agent3/cert.pem"), std::string::npos) << s.validate();
  mkdir((dir + "/agent3").c_str(), 0755);
  for (const char* f : {"/agent3/cert.pem", "/agent3/key.pem", "/agent3/permissions.p7s"})
    std::ofstream(dir + f) << "x";
  EXPECT_EQ(s.validate(), "");
  s.identity = "";
  EXPECT_EQ(s.validate(), "security: no identity given");
  s.identity = "agent3";
  s.plugin_dir = dir;
  EXPECT_NE(s.validate().find("no plugin"), std::string::npos);
  // A participant with files that are not credentials fails with Cyclone's error (thrown).
  s.plugin_dir = MADER_DDS_SECURITY_PLUGIN_DIR;
  setenv("CYCLONEDDS_URI",
         "<CycloneDDS><Domain><General><Interfaces><NetworkInterface name=\"lo\"/></Interfaces>"
         "</General></Domain></CycloneDDS>",
         1);  // loopback only
  EXPECT_THROW(dds::Participant(230, s), std::runtime_error);
  std::system(("rm -rf " + dir).c_str());
}

// The permissions `launcher/mader credentials` writes: an identity may publish in the partition
// named after it and in no other (so it cannot claim to write for agent 0), and subscribe
// everywhere. Checked by Cyclone's access control plugin when the writer is made.
TEST(Dds, AnIdentityMayPublishInItsOwnPartitionOnly) {
  char tmpl[] = "/tmp/mader-dds-creds.XXXXXX";
  ASSERT_NE(mkdtemp(tmpl), nullptr);
  const std::string dir = tmpl;
  const std::string cmd =
      "/usr/bin/python3 " MADER_SOURCE_DIR "/launcher/mader credentials " + dir +
      " --agents 1 >/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  setenv("CYCLONEDDS_URI",
         "<CycloneDDS><Domain><General><Interfaces><NetworkInterface name=\"lo\"/></Interfaces>"
         "</General></Domain></CycloneDDS>",
         1);  // loopback only
  {
    dds::Participant pp(230, dds::Security{dir, "hostile"});
    ASSERT_TRUE(pp.secure());
    dds::Qos q;
    dds::setDurableQos(&q);
    const dds_entity_t topic = pp.topic(&mader_msgs_Trajectory_desc, dds::kTrajectoryTopic);
    // Its own partition (the participant's publisher).
    EXPECT_GT(dds_create_writer(pp.publisher(), topic, q.get(), nullptr), 0);
    // Agent 0's partition: refused.
    auto writerIn = [&](const char* partition) {
      dds::Qos pq;
      dds_qset_partition(pq.get(), 1, &partition);
      const dds_entity_t pub = dds_create_publisher(pp.get(), pq.get(), nullptr);
      EXPECT_GT(pub, 0);
      return dds_create_writer(pub, topic, q.get(), nullptr);
    };
    EXPECT_EQ(writerIn("agent0"), DDS_RETCODE_NOT_ALLOWED_BY_SECURITY);
    EXPECT_EQ(writerIn("agent*"), DDS_RETCODE_NOT_ALLOWED_BY_SECURITY);
    EXPECT_EQ(writerIn("*"), DDS_RETCODE_NOT_ALLOWED_BY_SECURITY);
    EXPECT_GT(writerIn("hostile"), 0);
    // Reading every partition is allowed.
    EXPECT_GT(dds_create_reader(pp.subscriber(), topic, q.get(), nullptr), 0);
  }
  // A second call finds everything there and changes nothing.
  const std::string before = dir + "/agent0/cert.pem";
  std::ifstream a(before);
  const std::string cert((std::istreambuf_iterator<char>(a)), std::istreambuf_iterator<char>());
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::ifstream b(before);
  EXPECT_EQ(cert,
            std::string((std::istreambuf_iterator<char>(b)), std::istreambuf_iterator<char>()));
  std::system(("rm -rf " + dir).c_str());
}

}  // namespace
}  // namespace mader
