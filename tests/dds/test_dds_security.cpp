// DDS Security over loopback. The test makes its own PKI with the openssl command line: an
// identity CA, a permissions CA, a third CA no one trusts, identities, a governance document
// that protects the domain (join access control; discovery, liveliness, RTPS messages and topic
// data encrypted) and permissions, signed S/MIME by the permissions CA. A writer in this process
// publishes a nonce; readers in other processes (vgt_dds_listen, configured by CYCLONEDDS_URI
// alone) show who gets it: an authenticated participant does; a participant without security,
// one whose identity another CA signed and one with a copied certificate but not its key
// neither match nor read. Cyclone's own packet capture shows the nonce is not sent in the clear,
// against a capture of the plain configuration that holds it.
#include "run_command.hpp"

#include "vgt/dds/participant.hpp"
#include "vgt/dds/security.hpp"

#include "std_msgs.h"

#include <gtest/gtest.h>

#include <stdlib.h>
#include <unistd.h>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <thread>

namespace vgt::test {
namespace {

namespace fs = std::filesystem;

// A domain of its own per test process, so that tests running in parallel never match.
dds_domainid_t testDomain() {
  return static_cast<dds_domainid_t>(1 + getpid() % 200);
}

constexpr const char* kTopic = "rt/vgt/secure_header";
// Generous for a loaded 2-core machine: authentication is a few key agreements and signatures.
constexpr int kAuthenticatedTimeoutS = 60;
// How long an intruder listens while the authenticated reader's writer keeps publishing.
// Without security, discovery on loopback matches within a second.
constexpr int kIntruderTimeoutS = 10;

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

class DdsSecurityTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::temp_directory_path() / "vgt_dds_security_XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    dir = pattern;
    nonce = "secret " + std::to_string(getpid());
    makeCa("identity_ca");
    makeCa("permissions_ca");
    makeCa("other_ca");
    makeIdentity("writer", "identity_ca");
    makeIdentity("reader", "identity_ca");
    makeIdentity("stranger", "other_ca");
    writeGovernance();
    for (const char* who : {"writer", "reader", "stranger"}) writePermissions(who);
  }
  void TearDown() override {
    writer.reset();
    participant.reset();
    std::error_code ec;
    if (!dir.empty()) fs::remove_all(dir, ec);
  }

  std::string path(const std::string& name) const { return (fs::path(dir) / name).string(); }

  void openssl(const std::string& args) {
    const CommandResult r = runCommand("cd '" + dir + "' && openssl " + args + " 2>&1");
    ASSERT_EQ(r.exitCode, 0) << "openssl " << args << "\n" << r.out;
  }
  void makeCa(const std::string& name) {
    openssl("ecparam -name prime256v1 -genkey -noout -out " + name + ".key");
    openssl("req -x509 -new -key " + name + ".key -subj '/CN=" + name + "' -days 3650 -out " +
            name + ".pem");
  }
  void makeIdentity(const std::string& name, const std::string& ca) {
    openssl("ecparam -name prime256v1 -genkey -noout -out " + name + ".key");
    openssl("req -new -key " + name + ".key -subj '/CN=" + name + "' -out " + name + ".csr");
    openssl("x509 -req -in " + name + ".csr -CA " + ca + ".pem -CAkey " + ca +
            ".key -CAcreateserial -days 3650 -out " + name + ".pem");
  }
  void sign(const std::string& name) {
    openssl("smime -sign -text -in " + name + ".xml -out " + name +
            ".p7s -signer permissions_ca.pem -inkey permissions_ca.key");
  }
  void write(const std::string& name, const std::string& text) {
    std::ofstream out(path(name));
    out << text;
    ASSERT_TRUE(out.good()) << path(name);
  }
  void writeGovernance() {
    const std::string domain = std::to_string(testDomain());
    write("governance.xml",
          R"(<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id>)" +
              domain +
              R"(</id></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>ENCRYPT</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
)");
    sign("governance");
  }
  // Publish and subscribe on every topic of the test domain, for the subject of `who`'s
  // certificate.
  void writePermissions(const std::string& who) {
    const std::string domain = std::to_string(testDomain());
    write(who + "_permissions.xml",
          R"(<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name=")" +
              who +
              R"(">
      <subject_name>CN=)" +
              who + R"(</subject_name>
      <validity><not_before>2020-01-01T00:00:00</not_before><not_after>2099-01-01T00:00:00</not_after></validity>
      <allow_rule>
        <domains><id>)" +
              domain + R"(</id></domains>
        <publish><topics><topic>*</topic></topics></publish>
        <subscribe><topics><topic>*</topic></topics></subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
)");
    sign(who + "_permissions");
  }

  dds::SecurityFiles files(const std::string& who, const std::string& identityCa) const {
    return {path(identityCa + ".pem"),
            path(who + ".pem"),
            path(who + ".key"),
            path("permissions_ca.pem"),
            path("governance.p7s"),
            path(who + "_permissions.p7s"),
            {}};
  }
  std::string secureConfig(const std::string& who, const std::string& identityCa) const {
    auto config = dds::secureLoopbackConfig(files(who, identityCa));
    EXPECT_TRUE(config) << config.error();
    return config ? *config : std::string();
  }

  // This process's writer of kTopic, reliable, on a participant with `config`.
  void makeWriter(const std::string& config) {
    auto p = dds::Participant::create(testDomain(), config);
    ASSERT_TRUE(p) << p.error();
    participant = std::make_unique<dds::Participant>(std::move(*p));
    const dds_entity_t topic = dds_create_topic(
        participant->handle(), &std_msgs_msg_dds__Header__desc, kTopic, nullptr, nullptr);
    ASSERT_GT(topic, 0) << dds::errorText(topic);
    dds_qos_t* qos = dds_create_qos();
    dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
    const dds_entity_t w = dds_create_writer(participant->handle(), topic, qos, nullptr);
    dds_delete_qos(qos);
    ASSERT_GT(w, 0) << dds::errorText(w);
    writer = std::make_unique<dds::Entity>(w);
  }

  // vgt_dds_listen in another process with `config` as its CYCLONEDDS_URI, while this
  // process publishes the nonce every 50 ms.
  CommandResult listenWhilePublishing(const std::string& name, const std::string& config,
                                      int timeoutS) {
    write(name + ".xml", config);
    std::atomic<bool> done{false};
    CommandResult result{-1, {}};
    std::thread child([&] {
      result = runCommand("CYCLONEDDS_URI='file://" + path(name + ".xml") + "' " + VGT_DDS_LISTEN +
                          " " + std::to_string(testDomain()) + " " + kTopic + " " +
                          std::to_string(timeoutS) + " 2>&1");
      done = true;
    });
    std_msgs_msg_dds__Header_ sample{};
    sample.frame_id = nonce.data();
    while (!done) {
      const dds_return_t rc = dds_write(writer->get(), &sample);
      EXPECT_EQ(rc, DDS_RETCODE_OK) << dds::errorText(rc);
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    child.join();
    return result;
  }

  // The readers the writer ever matched.
  std::uint32_t writerMatches() const {
    dds_publication_matched_status_t s{};
    EXPECT_EQ(dds_get_publication_matched_status(writer->get(), &s), DDS_RETCODE_OK);
    return s.total_count;
  }

  // The authenticated reader, then an intruder with `intruderConfig` that listens for
  // kIntruderTimeoutS while the same writer, which has just delivered, keeps publishing.
  void expectIntruderIsShutOut(const std::string& intruderConfig) {
    makeWriter(secureConfig("writer", "identity_ca"));
    ASSERT_TRUE(writer);
    const CommandResult reader = listenWhilePublishing(
        "reader", secureConfig("reader", "identity_ca"), kAuthenticatedTimeoutS);
    EXPECT_EQ(reader.exitCode, 0) << reader.out;
    EXPECT_TRUE(contains(reader.out, "data " + nonce + "\n")) << reader.out;

    const CommandResult intruder =
        listenWhilePublishing("intruder", intruderConfig, kIntruderTimeoutS);
    // It ran (its participant and reader exist), took nothing, and matched nothing.
    EXPECT_EQ(intruder.exitCode, 1) << intruder.out;
    EXPECT_TRUE(contains(intruder.out, "ready\n")) << intruder.out;
    EXPECT_FALSE(contains(intruder.out, "data ")) << intruder.out;
    EXPECT_TRUE(contains(intruder.out, "matched 0\n")) << intruder.out;
    // The writer matched the authenticated reader and no one else.
    EXPECT_EQ(writerMatches(), 1U);
  }

  std::string dir;
  std::string nonce;
  std::unique_ptr<dds::Participant> participant;
  std::unique_ptr<dds::Entity> writer;
};

TEST_F(DdsSecurityTest, AuthenticatedParticipantsExchangeASample) {
  makeWriter(secureConfig("writer", "identity_ca"));
  ASSERT_TRUE(writer);
  const CommandResult r = listenWhilePublishing("reader", secureConfig("reader", "identity_ca"),
                                                kAuthenticatedTimeoutS);
  ASSERT_EQ(r.exitCode, 0) << r.out;
  EXPECT_TRUE(contains(r.out, "data " + nonce + "\n")) << r.out;
  EXPECT_TRUE(contains(r.out, "matched 1\n")) << r.out;
  EXPECT_EQ(writerMatches(), 1U);
}

TEST_F(DdsSecurityTest, AParticipantWithoutSecurityNeitherMatchesNorReads) {
  expectIntruderIsShutOut(dds::loopbackConfig());
}

TEST_F(DdsSecurityTest, AnIdentityFromAnotherCaIsNotMatched) {
  // The stranger's own configuration is consistent: it trusts the CA that signed it, and its
  // permissions are signed by the domain's permissions CA.
  expectIntruderIsShutOut(secureConfig("stranger", "other_ca"));
}

TEST_F(DdsSecurityTest, ACopiedCertificateWithoutItsKeyIsNotMatched) {
  // The reader's certificate and permissions, with a key of its own: Cyclone creates the
  // participant (it does not check the key against the certificate), and the handshake's
  // signature, made with the wrong key, fails at the writer.
  dds::SecurityFiles f = files("reader", "identity_ca");
  f.privateKey = path("stranger.key");
  auto config = dds::secureLoopbackConfig(f);
  ASSERT_TRUE(config) << config.error();
  expectIntruderIsShutOut(*config);
}

// `config` with Cyclone writing every packet it sends and receives to `pcapFile`.
std::string withPacketCapture(const std::string& config, const std::string& pcapFile) {
  const std::string end = "</Domain>";
  const std::size_t at = config.rfind(end);
  EXPECT_NE(at, std::string::npos) << config;
  if (at == std::string::npos) return config;
  return config.substr(0, at) + "<Tracing><PacketCaptureFile>" + pcapFile +
         "</PacketCaptureFile></Tracing>" + config.substr(at);
}

std::string fileText(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST_F(DdsSecurityTest, TheSampleIsNotOnTheWireInTheClear) {
  // The writer's packets, as Cyclone sends them, with the secure configurations...
  makeWriter(withPacketCapture(secureConfig("writer", "identity_ca"), path("secure.pcap")));
  ASSERT_TRUE(writer);
  const CommandResult secure = listenWhilePublishing(
      "reader", secureConfig("reader", "identity_ca"), kAuthenticatedTimeoutS);
  ASSERT_EQ(secure.exitCode, 0) << secure.out;
  writer.reset();
  participant.reset();  // the domain with it, which closes the capture
  // ...and with the plain ones, where the nonce is in the packets as it was written.
  makeWriter(withPacketCapture(dds::loopbackConfig(), path("plain.pcap")));
  ASSERT_TRUE(writer);
  const CommandResult plain =
      listenWhilePublishing("plain", dds::loopbackConfig(), kAuthenticatedTimeoutS);
  ASSERT_EQ(plain.exitCode, 0) << plain.out;
  writer.reset();
  participant.reset();

  const std::string securePackets = fileText(path("secure.pcap"));
  const std::string plainPackets = fileText(path("plain.pcap"));
  EXPECT_TRUE(contains(plainPackets, nonce)) << plainPackets.size() << " bytes";
  // Discovery and the handshake went through it: it is not empty.
  EXPECT_GT(securePackets.size(), plainPackets.size() / 2);
  EXPECT_FALSE(contains(securePackets, nonce));
  // Nor the topic's name, which encrypted discovery keeps to the authenticated.
  EXPECT_TRUE(contains(plainPackets, kTopic));
  EXPECT_FALSE(contains(securePackets, kTopic));
}

TEST_F(DdsSecurityTest, AGovernanceSignedByAnotherCaIsRefused) {
  {
    auto good = dds::Participant::create(testDomain(), secureConfig("writer", "identity_ca"));
    ASSERT_TRUE(good) << good.error();
  }
  openssl(
      "smime -sign -text -in governance.xml -out governance.p7s -signer other_ca.pem -inkey "
      "other_ca.key");
  auto p = dds::Participant::create(testDomain(), secureConfig("writer", "identity_ca"));
  ASSERT_FALSE(p);
  EXPECT_TRUE(contains(p.error(), "DDS participant on domain " + std::to_string(testDomain())))
      << p.error();
}

// Copies of the writer's files in `folder` (under the test's directory), its SecurityFiles.
dds::SecurityFiles copiedTo(const dds::SecurityFiles& original, const fs::path& folder) {
  fs::create_directory(folder);
  dds::SecurityFiles f = original;
  for (std::string* p : {&f.identityCa, &f.identityCertificate, &f.privateKey, &f.permissionsCa,
                         &f.governance, &f.permissions}) {
    const fs::path copy = folder / fs::path(*p).filename();
    fs::copy_file(*p, copy);
    *p = copy.string();
  }
  return f;
}

TEST_F(DdsSecurityTest, PathsWithXmlSpecialCharactersAreReadAsTheyAre) {
  const dds::SecurityFiles f =
      copiedTo(files("writer", "identity_ca"), fs::path(dir) / "a & b <c> 'd'");
  auto config = dds::secureLoopbackConfig(f);
  ASSERT_TRUE(config) << config.error();
  auto p = dds::Participant::create(testDomain(), *config);
  EXPECT_TRUE(p) << p.error();
}

TEST_F(DdsSecurityTest, ADocumentPathWithADoubleQuoteIsRefused) {
  const dds::SecurityFiles quoted =
      copiedTo(files("writer", "identity_ca"), fs::path(dir) / "a \"b\"");
  dds::SecurityFiles f = quoted;
  f.governance = path("governance.p7s");
  auto config = dds::secureLoopbackConfig(f);
  ASSERT_FALSE(config);
  EXPECT_TRUE(contains(config.error(), "permissions " + quoted.permissions)) << config.error();
  f = quoted;
  f.permissions = path("writer_permissions.p7s");
  config = dds::secureLoopbackConfig(f);
  ASSERT_FALSE(config);
  EXPECT_TRUE(contains(config.error(), "governance " + quoted.governance)) << config.error();
  // The certificates and the key may have one.
  f.governance = path("governance.p7s");
  config = dds::secureLoopbackConfig(f);
  ASSERT_TRUE(config) << config.error();
  auto p = dds::Participant::create(testDomain(), *config);
  EXPECT_TRUE(p) << p.error();
}

TEST_F(DdsSecurityTest, AMissingFileIsNamedWithItsField) {
  const std::vector<std::pair<const char*, std::string dds::SecurityFiles::*>> fields = {
      {"identityCa", &dds::SecurityFiles::identityCa},
      {"identityCertificate", &dds::SecurityFiles::identityCertificate},
      {"privateKey", &dds::SecurityFiles::privateKey},
      {"permissionsCa", &dds::SecurityFiles::permissionsCa},
      {"governance", &dds::SecurityFiles::governance},
      {"permissions", &dds::SecurityFiles::permissions}};
  ASSERT_TRUE(dds::secureLoopbackConfig(files("writer", "identity_ca")));
  for (const auto& [name, member] : fields) {
    dds::SecurityFiles f = files("writer", "identity_ca");
    f.*member = path("no_such_file.pem");
    auto config = dds::secureLoopbackConfig(f);
    ASSERT_FALSE(config) << name;
    EXPECT_TRUE(contains(config.error(), std::string(name) + " " + path("no_such_file.pem")))
        << config.error();
    // A directory is not a file either.
    f.*member = dir;
    EXPECT_FALSE(dds::secureLoopbackConfig(f)) << name;
  }
}

TEST_F(DdsSecurityTest, APluginDirectoryWithoutThePluginsIsRefused) {
  dds::SecurityFiles f = files("writer", "identity_ca");
  f.pluginDirectory = dir;
  auto config = dds::secureLoopbackConfig(f);
  ASSERT_FALSE(config);
  EXPECT_TRUE(contains(config.error(), path("libdds_security_auth.so"))) << config.error();
}

}  // namespace
}  // namespace vgt::test
