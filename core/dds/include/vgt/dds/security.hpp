#pragma once
// DDS Security (OMG DDS Security 1.1) for Cyclone DDS: a domain configuration that loads
// Cyclone's builtin plugins, PKI-DH authentication, access control by signed governance and
// permissions documents, and AES-GCM-GMAC cryptography. Which protection the domain gets
// (encrypted discovery, liveliness, RTPS messages, topic data) is the governance document's;
// the configuration only names the files. docs/distributed.md, "DDS Security".

#include "vgt/result.hpp"

#include <string>

namespace vgt::dds {

// The files one participant's identity and permissions are in. Paths may be relative (they are
// made absolute); the two documents' paths must not contain a '"', which Cyclone 0.10's access
// control does not open. The private key must not be password-protected.
struct SecurityFiles {
  std::string identityCa;           // PEM: the CA whose signature identities must carry
  std::string identityCertificate;  // PEM: this participant's certificate, signed by identityCa
  std::string privateKey;           // PEM: its key
  std::string permissionsCa;        // PEM: the CA that signed both documents below
  std::string governance;           // S/MIME (governance.p7s): the domain's protection rules
  std::string permissions;          // S/MIME (permissions.p7s): this identity's grants
  // Where libdds_security_{auth,ac,crypto}.so are. Empty: Cyclone looks them up by name, on the
  // library search path and, in Debian's libddsc, in its own folder (libddsc0debian/).
  std::string pluginDirectory;
};

// The <Security> element of a Cyclone domain configuration for `files`, or an error naming the
// field and the file that does not exist (or is not a regular file).
Result<std::string> securityElement(const SecurityFiles& files);

// loopbackConfig() with DDS Security: the same interface, peers and discovery, and the
// security plugins configured for `files`. For Participant::create or CYCLONEDDS_URI.
Result<std::string> secureLoopbackConfig(const SecurityFiles& files);

}  // namespace vgt::dds
