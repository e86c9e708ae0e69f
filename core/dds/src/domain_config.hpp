#pragma once
// The pieces of a Cyclone XML configuration that the loopback and the secure loopback
// configurations share (participant.cpp, security.cpp).

#include <string>

namespace vgt::dds::detail {

// The <General> and <Discovery> elements of loopbackConfig().
std::string loopbackElements();

// `elements` inside a domain that applies to every domain id.
std::string domainConfig(const std::string& elements);

}  // namespace vgt::dds::detail
