#include "tlm/initiator.h"

#include <atomic>

namespace vp {

namespace {
std::atomic<uint32_t> g_next_key{0};
} // namespace

InitiatorTag::InitiatorTag(std::string name)
    : m_name(std::move(name)), m_key(g_next_key.fetch_add(1, std::memory_order_relaxed)) {}

} // namespace vp
