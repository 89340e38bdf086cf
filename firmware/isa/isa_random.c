/* Runs the random instruction bodies (isa_random.h) for one thread: the initial registers and
   scratch words are a hash of (thread, body, index), a quarter of them special values (zeros,
   extremes, NaNs, infinities, subnormals, small integers), so that the bodies' branches and
   operations take different paths in different threads. */
#include "isa_random.h"

void isa_random_body_0(const uint32_t* init, IsaRandomState* out);
void isa_random_body_1(const uint32_t* init, IsaRandomState* out);
void isa_random_body_2(const uint32_t* init, IsaRandomState* out);
void isa_random_body_3(const uint32_t* init, IsaRandomState* out);

static uint32_t mix(uint32_t v) {
  v ^= v >> 16;
  v *= 0x7feb352du;
  v ^= v >> 15;
  v *= 0x846ca68bu;
  v ^= v >> 16;
  return v;
}

static const uint32_t SPECIAL[] = {
    0u,          1u,          0xffffffffu, 0x80000000u, 0x7fffffffu, 2u,          0x3f800000u,
    0xbf800000u, 0x7f800000u, 0xff800000u, 0x7fc00000u, 0x7f800001u, 0x00000001u, 0x007fffffu,
    0x00800000u, 0x7f7fffffu, 0x4f000000u, 0xcf000000u, 0x80000001u, 0x0000ffffu,
};

static uint32_t initial(uint32_t thread, uint32_t body, uint32_t i) {
  const uint32_t h = mix(thread * 0x9e3779b9u ^ mix(body * 1000u + i + 0x51ed270bu));
  if ((h & 3u) == 0u)
    return SPECIAL[(h >> 2) % (sizeof SPECIAL / sizeof SPECIAL[0])];
  if ((h & 7u) == 1u) /* a moderate float */
    return (h & 0x80000000u) | ((112u + (h >> 3) % 32u) << 23) | (mix(h) & 0x7fffffu);
  return mix(h ^ 0xdeadbeefu) >> ((h >> 8) & 3u) * 8u;
}

void isa_random_thread(uint32_t thread, IsaRandomState* out) {
  for (uint32_t b = 0; b < ISA_RANDOM_BODIES; ++b) {
    uint32_t init[64];
    for (uint32_t i = 0; i < 64u; ++i)
      init[i] = initial(thread, b, i);
    IsaRandomState* s = &out[b];
    for (uint32_t i = 0; i < 32u; ++i)
      s->x[i] = s->f[i] = 0;
    s->fcsr = s->pad = 0;
    for (uint32_t i = 0; i < ISA_RANDOM_SCRATCH_WORDS; ++i)
      s->scratch[i] = initial(thread, b, 64u + i);
    switch (b) {
    case 0:
      isa_random_body_0(init, s);
      break;
    case 1:
      isa_random_body_1(init, s);
      break;
    case 2:
      isa_random_body_2(init, s);
      break;
    default:
      isa_random_body_3(init, s);
      break;
    }
  }
}
