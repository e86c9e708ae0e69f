#include "vgt/dds/security.hpp"
#include "xml_text.hpp"

#include "domain_config.hpp"

#include <filesystem>
#include <system_error>
#include <utility>

namespace vgt::dds {
namespace {

// The absolute path of an existing regular file, or an error naming `field` and the path.
Result<std::string> existingFile(const char* field, const std::string& path) {
  if (path.empty()) return fail(std::string("DDS Security: ") + field + " is not set");
  std::error_code ec;
  const std::filesystem::path absolute = std::filesystem::absolute(path, ec);
  if (ec) return fail(std::string("DDS Security: ") + field + " " + path + ": " + ec.message());
  if (!std::filesystem::is_regular_file(absolute, ec))
    return fail(std::string("DDS Security: ") + field + " " + absolute.string() + ": no such file");
  return absolute.string();
}

// Cyclone's security properties take URIs; "file:" and an absolute path is the form it reads.
std::string fileUri(const std::string& absolutePath) {
  return xmlEscaped("file:" + absolutePath);
}

// The <Library> element of one plugin. Without a directory, the plain name: Cyclone's dlopen
// tries lib<name>.so on the search path, and Debian's libddsc then its libddsc0debian folder.
Result<std::string> library(const std::string& directory, const char* name, const char* init,
                            const char* finalize) {
  std::string path = name;
  if (!directory.empty()) {
    const std::string file = (std::filesystem::path(directory) / ("lib" + path + ".so")).string();
    auto found = existingFile("plugin", file);
    if (!found) return fail(found.error());
    path = std::move(*found);
  }
  return R"(<Library path=")" + xmlEscaped(path) + R"(" initFunction=")" + init +
         R"(" finalizeFunction=")" + finalize + R"("/>)";
}

}  // namespace

Result<std::string> securityElement(const SecurityFiles& files) {
  struct Field {
    const char* name;
    const std::string* path;
    std::string uri;
  };
  Field fields[] = {{"identityCa", &files.identityCa, {}},
                    {"identityCertificate", &files.identityCertificate, {}},
                    {"privateKey", &files.privateKey, {}},
                    {"permissionsCa", &files.permissionsCa, {}},
                    {"governance", &files.governance, {}},
                    {"permissions", &files.permissions, {}}};
  for (Field& f : fields) {
    auto path = existingFile(f.name, *f.path);
    if (!path) return fail(path.error());
    f.uri = fileUri(*path);
  }
  // Found by trying: the access control plugin does not find a document whose path has a '"'
  // ("File could not be found"), escaped like the other paths, which take any character.
  for (const Field* f : {&fields[4], &fields[5]}) {
    if (f->path->find('"') != std::string::npos)
      return fail(std::string("DDS Security: ") + f->name + " " + *f->path +
                  ": Cyclone 0.10 does not open a document whose path has a '\"'");
  }
  const std::string& dir = files.pluginDirectory;
  auto auth = library(dir, "dds_security_auth", "init_authentication", "finalize_authentication");
  if (!auth) return fail(auth.error());
  auto ac = library(dir, "dds_security_ac", "init_access_control", "finalize_access_control");
  if (!ac) return fail(ac.error());
  auto crypto = library(dir, "dds_security_crypto", "init_crypto", "finalize_crypto");
  if (!crypto) return fail(crypto.error());

  return "<Security><Authentication>" + *auth + "<IdentityCA>" + fields[0].uri +
         "</IdentityCA><IdentityCertificate>" + fields[1].uri +
         "</IdentityCertificate><PrivateKey>" + fields[2].uri +
         "</PrivateKey></Authentication><AccessControl>" + *ac + "<PermissionsCA>" + fields[3].uri +
         "</PermissionsCA><Governance>" + fields[4].uri + "</Governance><Permissions>" +
         fields[5].uri + "</Permissions></AccessControl><Cryptographic>" + *crypto +
         "</Cryptographic></Security>";
}

Result<std::string> secureLoopbackConfig(const SecurityFiles& files) {
  auto security = securityElement(files);
  if (!security) return fail(security.error());
  return detail::domainConfig(detail::loopbackElements() + *security);
}

}  // namespace vgt::dds
