#pragma once
/// Who issued a transaction: an ignorable TLM-2.0 extension that plays the part of an AXI ID,
/// so that targets and interconnects behind a shared port still attribute each transaction to
/// the core or pipeline that issued it (per-initiator bus and memory statistics).
///
/// An initiator that stands for several (a SIMT cluster's cores behind one port) sets its own
/// tag on each transaction; the router sets the tag of the socket a transaction arrived on when
/// none is set, and leaves a set one alone. Receivers index their per-initiator state by key().

#include <tlm>

#include <cstdint>
#include <string>

namespace vp {

class InitiatorTag : public tlm::tlm_extension<InitiatorTag> {
public:
  /// `name` is a dotted stat path ("simt.core3"); keys are dense from 0, one per tag made in
  /// this process.
  explicit InitiatorTag(std::string name);

  const std::string& name() const { return m_name; }
  uint32_t key() const { return m_key; }

  /// Tags are owned by their initiator, never by a payload: clone() and copy_from() keep the
  /// identity (the clone names the same initiator).
  tlm::tlm_extension_base* clone() const override { return new InitiatorTag(*this); }
  void copy_from(const tlm::tlm_extension_base& other) override {
    *this = static_cast<const InitiatorTag&>(other);
  }

  /// The tag on `tx`, or nullptr.
  static const InitiatorTag* of(const tlm::tlm_generic_payload& tx) {
    return tx.get_extension<InitiatorTag>();
  }

  /// Sets `tag` on `tx` for one call and restores the payload's previous tag after it (an
  /// exception included); `tag` nullptr leaves the payload alone.
  class Scope {
  public:
    Scope(tlm::tlm_generic_payload& tx, InitiatorTag* tag)
        : m_tx(tx), m_previous(tag ? tx.set_extension(tag) : nullptr), m_set(tag != nullptr) {}
    ~Scope() {
      if (!m_set)
        return;
      if (m_previous)
        m_tx.set_extension(m_previous);
      else
        m_tx.clear_extension<InitiatorTag>();
    }
    Scope(const Scope&) = delete;
    Scope& operator=(const Scope&) = delete;

  private:
    tlm::tlm_generic_payload& m_tx;
    InitiatorTag* m_previous;
    bool m_set;
  };

private:
  InitiatorTag(const InitiatorTag&) = default;
  InitiatorTag& operator=(const InitiatorTag&) = default;

  std::string m_name;
  uint32_t m_key;
};

} // namespace vp
