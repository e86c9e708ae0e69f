#include "vgt/dds/participant.hpp"

#include "domain_config.hpp"

namespace vgt::dds {

Entity& Entity::operator=(Entity&& other) noexcept {
  if (this != &other) {
    reset();
    handle_ = other.handle_;
    other.handle_ = 0;
  }
  return *this;
}

void Entity::reset() {
  if (handle_ > 0) dds_delete(handle_);
  handle_ = 0;
}

namespace detail {

std::string loopbackElements() {
  // MaxAutoParticipantIndex bounds the unicast discovery: Cyclone sends its SPDP to the
  // ports of indices 0..max on each peer, so it must exceed the participants one host runs.
  return R"(<General><Interfaces><NetworkInterface name="lo"/></Interfaces>)"
         R"(<AllowMulticast>false</AllowMulticast></General>)"
         R"(<Discovery><ParticipantIndex>auto</ParticipantIndex>)"
         R"(<MaxAutoParticipantIndex>32</MaxAutoParticipantIndex>)"
         R"(<Peers><Peer address="127.0.0.1"/></Peers></Discovery>)";
}

std::string domainConfig(const std::string& elements) {
  return R"(<CycloneDDS><Domain Id="any">)" + elements + "</Domain></CycloneDDS>";
}

}  // namespace detail

std::string loopbackConfig() {
  return detail::domainConfig(detail::loopbackElements());
}

std::string errorText(dds_return_t code) {
  const char* s = dds_strretcode(code);
  return s ? s : "DDS error " + std::to_string(code);
}

Result<Participant> Participant::create(dds_domainid_t domain, const std::string& configXml) {
  Entity dom;
  if (!configXml.empty()) {
    const dds_entity_t d = dds_create_domain(domain, configXml.c_str());
    // An existing domain keeps its configuration: that is not an error for the participant.
    if (d < 0 && d != DDS_RETCODE_PRECONDITION_NOT_MET)
      return fail("DDS domain " + std::to_string(domain) + ": " + errorText(d));
    if (d > 0) dom = Entity(d);
  }
  const dds_entity_t p = dds_create_participant(domain, nullptr, nullptr);
  if (p < 0)
    return fail("DDS participant on domain " + std::to_string(domain) + ": " + errorText(p));
  return Participant(std::move(dom), Entity(p), domain);
}

}  // namespace vgt::dds
