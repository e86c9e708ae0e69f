#pragma once
// A DDS domain participant (Eclipse Cyclone DDS, C API) and the ownership of the entities made
// under it. Cyclone's entities are integer handles freed by dds_delete; Entity owns one, so a
// writer, a topic or a participant is freed exactly once, children before their parent
// (dds_delete of a participant deletes what it holds as well). docs/distributed.md.

#include "vgt/result.hpp"

#include <dds/dds.h>

#include <string>

namespace vgt::dds {

// A Cyclone DDS handle, deleted with the object. Move-only.
class Entity {
 public:
  Entity() = default;
  explicit Entity(dds_entity_t handle) : handle_(handle) {}
  ~Entity() { reset(); }
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;
  Entity(Entity&& other) noexcept : handle_(other.handle_) { other.handle_ = 0; }
  Entity& operator=(Entity&& other) noexcept;

  dds_entity_t get() const { return handle_; }
  explicit operator bool() const { return handle_ > 0; }
  void reset();

 private:
  dds_entity_t handle_ = 0;
};

// A Cyclone XML configuration for one machine: the loopback interface only, no multicast,
// discovery by unicast to 127.0.0.1 with automatic participant indices, so that several
// processes on this host find each other and nothing leaves it. Tests set it as CYCLONEDDS_URI
// (or pass it to Participant::create).
std::string loopbackConfig();

// The DDS error text for a negative return code, e.g. "DDS_RETCODE_BAD_PARAMETER".
std::string errorText(dds_return_t code);

class Participant {
 public:
  // A participant on `domain`. With a non-empty `configXml` (a Cyclone configuration, the text
  // itself, not a file name) the domain is created with it; otherwise Cyclone reads its usual
  // configuration (the CYCLONEDDS_URI environment variable, else its defaults). A domain that
  // already exists in this process keeps its configuration. The participant that created the
  // domain owns it: deleting that participant deletes the domain, and with it every other
  // participant of this process on it, so it is the one to outlive the others.
  static Result<Participant> create(dds_domainid_t domain, const std::string& configXml = {});

  dds_entity_t handle() const { return participant_.get(); }
  dds_domainid_t domain() const { return domainId_; }

 private:
  Participant(Entity domain, Entity participant, dds_domainid_t id)
      : domain_(std::move(domain)), participant_(std::move(participant)), domainId_(id) {}
  // Declared first so that it is deleted last.
  Entity domain_;
  Entity participant_;
  dds_domainid_t domainId_ = 0;
};

}  // namespace vgt::dds
