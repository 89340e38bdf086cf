#include "models/grug/grug_unit.h"

#include "models/grug/generated/grug_regs.h"
#include "models/grug_core/grug_projection.h"

#include "firmware/include/grug_layout.h"
#include "tlm/log.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace grug {

namespace rdl = grug_regs;

namespace {

constexpr const char* COMPONENT = "grug";

void check_param(bool ok, const std::string& unit, const std::string& what) {
  if (!ok)
    throw std::invalid_argument("grug::GrugUnit '" + unit + "': " + what);
}

} // namespace

GrugInstances parse_instances(const std::string& text) {
  if (text == "shared")
    return GrugInstances::SHARED;
  if (text == "per_core")
    return GrugInstances::PER_CORE;
  throw std::invalid_argument("GrUG instances '" + text + "' is neither shared nor per_core");
}

const char* to_string(GrugInstances instances) {
  return instances == GrugInstances::PER_CORE ? "per_core" : "shared";
}

GrugUnitParams GrugUnitParams::from_config(vp::Config& config, const sc_core::sc_time& cycle) {
  GrugUnitParams p;
  p.cycle = cycle;
  p.lanes = static_cast<uint32_t>(config.get_in_range<uint64_t>(
      "grug.lanes", p.lanes, 1, TRAV_MAX_LANES,
      "rays the GrUG projection/hash pipeline accepts per cycle (vector width)"));
  p.hit_latency = static_cast<uint32_t>(config.get_in_range<uint64_t>(
      "grug.cache.hit_latency", p.hit_latency, 1, 1000,
      "cycles from a hash-table cache lookup to the result on a hit"));
  p.mshrs = static_cast<uint32_t>(config.get_in_range<uint64_t>(
      "grug.cache.mshrs", p.mshrs, 0, 64,
      "outstanding hash-table cache misses; 0: blocking cache, a miss stalls the pipeline"));
  p.register_latency = vp::Device::register_latency_key(config, "grug.register_latency",
                                                        p.register_latency, "GrUG unit");
  p.instances = parse_instances(config.get_enum(
      "grug.instances", to_string(p.instances), {"shared", "per_core"},
      "per_core: each issuing core gets its own pipeline and hash-table cache (the paper's "
      "'stand-alone processing block inside of a processor', Table II's cache per processor "
      "core), behind the one register block and bus port; shared: one pipeline and cache for "
      "every core (a study option)"));
  p.cache.size_bytes =
      config.get_in_range<uint64_t>("grug.cache.size", p.cache.size_bytes, 4, uint64_t{1} << 30,
                                    "hash-table cache capacity in bytes");
  p.cache.ways = static_cast<uint32_t>(config.get_in_range<uint64_t>(
      "grug.cache.ways", p.cache.ways, 1, 1024, "hash-table cache ways"));
  p.cache.line_bytes = static_cast<uint32_t>(config.get_in_range<uint64_t>(
      "grug.cache.line", p.cache.line_bytes, 4, 4096,
      "hash-table cache line size in bytes (the paper does not give it; one 64-byte burst)"));
  p.cache.replacement =
      parse_replacement(config.get_enum("grug.cache.replacement", "lru", {"lru", "fifo", "random"},
                                        "hash-table cache replacement policy"));
  p.cache.seed = config.get<uint64_t>("grug.cache.seed", p.cache.seed,
                                      "seed of the random replacement policy");
  try {
    const HashCache probe(p.cache);
  } catch (const std::invalid_argument& e) {
    throw vp::ConfigError(std::string("config keys grug.cache.{size,ways,line}: ") + e.what());
  }
  return p;
}

GrugUnit::Pipeline::Pipeline(const GrugUnitParams& params, std::string initiator)
    : cache(params.cache), mshr_free(params.mshrs, 0), tag(std::move(initiator)),
      name(tag.name().substr(tag.name().rfind('.') + 1)) {}

void GrugUnit::Pipeline::idle() {
  cache.invalidate_all();
  issue.clear();
  inflight.clear();
  std::fill(mshr_free.begin(), mshr_free.end(), 0);
  busy_until = 0;
}

GrugUnit::GrugUnit(const sc_core::sc_module_name& name, const GrugUnitParams& params,
                   vp::StatGroup* stats_parent)
    : vp::Device(name, rdl::BLOCK, params.cycle, params.register_latency, stats_parent),
      m_params(params), m_line(params.cache.line_bytes), out("out"), trav_in("trav_in"),
      irq("irq") {
  check_param(params.lanes >= 1 && params.lanes <= TRAV_MAX_LANES, this->name(),
              "lanes " + std::to_string(params.lanes) + " is outside 1.." +
                  std::to_string(TRAV_MAX_LANES));
  check_param(params.hit_latency >= 1, this->name(), "hit_latency must be at least 1 cycle");
  check_param(params.mshrs <= 64, this->name(),
              "mshrs " + std::to_string(params.mshrs) + " is above 64");
  check_param(params.cycle > sc_core::SC_ZERO_TIME, this->name(), "cycle must be positive");
  m_cycle_ps = static_cast<uint64_t>(std::llround(params.cycle.to_seconds() * 1e12));
  if (params.instances == GrugInstances::SHARED)
    pipeline_for(0); // the one instance; its construction checks the cache geometry
  else
    (void)HashCache(params.cache); // checks the geometry before the first request
  trav_in.bind(*this);
  irq.initialize(false);

  m_stat_requests = &stats().counter("requests", "count", "warp-wide grug.trav requests");
  m_stat_rays = &stats().counter("rays", "count", "rays (active lanes) hashed");
  vp::StatGroup& cache = stats().child("cache");
  m_stat_hits = &cache.counter("hits", "count", "hash-table cache lookups that hit");
  m_stat_misses =
      &cache.counter("misses", "count", "hash-table cache lookups that missed and fetched a line");
  m_stat_merged = &cache.counter("mshr_merges", "count",
                                 "lookups of a line already being fetched (waited for it)");
  m_stat_stall_cycles =
      &stats().counter("stall_cycles", "cycles", "cycles the pipeline stalled on cache misses");
  m_stat_errors = &stats().counter("errors", "count", "lanes that raised an ERROR flag");
  m_stat_bus_errors =
      &stats().counter("bus_errors", "count", "line fetches answered with a bus error");
  // Log2 buckets: a unit shared by 30 cores answers in tens of thousands of cycles, one per
  // core in tens.
  m_stat_latency = &stats().log2_histogram(
      "latency", "cycles", "request latency, issue to last lane's result (log2 buckets)", 40);
  cache.formula("hit_rate", "ratio", "cache hits / lookups", [this] {
    const double lookups = static_cast<double>(m_stat_hits->value() + m_stat_misses->value());
    return lookups > 0 ? static_cast<double>(m_stat_hits->value()) / lookups : 0.0;
  });
  stats().formula("instances", "count",
                  "GrUG pipelines with their own hash-table cache (grug.instances: shared 1, "
                  "per_core one per core that has issued)",
                  [this] { return static_cast<double>(m_instance_count); });

  regs.reg(rdl::CTRL_INDEX).on_write(this, &GrugUnit::write_ctrl);
  for (size_t index :
       {rdl::CONFIG_INDEX, rdl::HASH_TABLE_BASE_INDEX, rdl::GROUP_TABLE_BASE_INDEX}) {
    vp::Register& reg = regs.reg(index);
    reg.on_write(
        [this, &reg](uint32_t old_value, uint32_t) { write_locked_config(reg, old_value); });
  }
  regs.reg(rdl::ERROR_INDEX).on_write(this, &GrugUnit::write_irq_state);
  regs.reg(rdl::INT_ENABLE_INDEX).on_write(this, &GrugUnit::write_irq_state);
  regs.reg(rdl::STATUS_INDEX).sync_on_read().on_read(this, &GrugUnit::read_status);
  regs.reg(rdl::CACHE_CTRL_INDEX).on_write(this, &GrugUnit::write_cache_ctrl);
  regs.reg(rdl::PERF_CTRL_INDEX).on_write(this, &GrugUnit::write_perf_ctrl);
  reset_state();
}

void GrugUnit::reset() {
  reset_state();
  update_irq();
}

void GrugUnit::reset_state() {
  regs.reset();
  regs.reg(rdl::CACHE_SIZE_INDEX).set(static_cast<uint32_t>(m_params.cache.size_bytes));
  regs.reg(rdl::CACHE_WAYS_INDEX).set(m_params.cache.ways);
  regs.reg(rdl::CACHE_LINE_INDEX).set(m_params.cache.line_bytes);
  for (const auto& pipeline : m_pipelines)
    if (pipeline)
      pipeline->idle();
  m_warned_disabled = false;
}

size_t GrugUnit::pipeline_index(uint32_t source) const {
  return m_params.instances == GrugInstances::PER_CORE ? source : 0;
}

GrugUnit::Pipeline& GrugUnit::pipeline_for(uint32_t source) {
  const size_t index = pipeline_index(source);
  if (index >= m_pipelines.size())
    m_pipelines.resize(index + 1);
  if (!m_pipelines[index]) {
    m_pipelines[index] = std::make_unique<Pipeline>(
        m_params, std::string(basename()) + ".pipeline" + std::to_string(index));
    ++m_instance_count;
  }
  return *m_pipelines[index];
}

const HashCache& GrugUnit::cache(uint32_t source) const {
  const size_t index = pipeline_index(source);
  if (index >= m_pipelines.size() || !m_pipelines[index])
    throw std::out_of_range(std::string("grug::GrugUnit '") + name() + "': core " +
                            std::to_string(source) + " has no GrUG instance yet (per_core)");
  return m_pipelines[index]->cache;
}

bool GrugUnit::enabled() const {
  return (regs.find(rdl::CTRL_OFFSET)->get() & rdl::CTRL_ENABLE_MASK) != 0;
}

const char* GrugUnit::config_problem() const {
  const vp::Register& config = *regs.find(rdl::CONFIG_OFFSET);
  const uint32_t log2 = config.field(rdl::CONFIG_GRID_LOG2_MASK);
  const uint32_t entry = config.field(rdl::CONFIG_ENTRY_BYTES_MASK);
  if (log2 < GRID_LOG2_MIN || log2 > GRID_LOG2_MAX)
    return "CONFIG.GRID_LOG2 is outside 7..9";
  if (entry != 2 && entry != 4)
    return "CONFIG.ENTRY_BYTES is neither 2 nor 4";
  if (regs.find(rdl::HASH_TABLE_BASE_OFFSET)->get() % entry != 0)
    return "HASH_TABLE_BASE is not aligned to CONFIG.ENTRY_BYTES";
  if (regs.find(rdl::GROUP_TABLE_BASE_OFFSET)->get() % 4 != 0)
    return "GROUP_TABLE_BASE is not aligned to 4";
  return nullptr;
}

void GrugUnit::write_ctrl(uint32_t old_value, uint32_t new_value) {
  vp::Register& ctrl = regs.reg(rdl::CTRL_INDEX);
  if (new_value & rdl::CTRL_SOFT_RESET_MASK) {
    soft_reset();
    return;
  }
  const bool was = (old_value & rdl::CTRL_ENABLE_MASK) != 0;
  const bool now = (new_value & rdl::CTRL_ENABLE_MASK) != 0;
  if (now && !was) {
    if (const char* problem = config_problem()) {
      vp::log_warning(COMPONENT, "{}: enable refused: {} (ERROR.CONFIG_INVALID)", name(), problem);
      ctrl.clear_bits(rdl::CTRL_ENABLE_MASK);
      raise_error(rdl::ERROR_CONFIG_INVALID_MASK, 1);
      return;
    }
    m_warned_disabled = false;
  }
}

void GrugUnit::write_locked_config(vp::Register& reg, uint32_t old_value) {
  if (!enabled())
    return;
  vp::log_warning(COMPONENT,
                  "{}: write to {} while CTRL.ENABLE is set ignored "
                  "(ERROR.CONFIG_INVALID)",
                  name(), reg.name());
  reg.set(old_value);
  raise_error(rdl::ERROR_CONFIG_INVALID_MASK, 1);
}

void GrugUnit::write_irq_state(uint32_t, uint32_t) {
  update_irq();
}

uint32_t GrugUnit::read_status() {
  const vp::Register& error = *regs.find(rdl::ERROR_OFFSET);
  const vp::Register& enable = *regs.find(rdl::INT_ENABLE_OFFSET);
  uint32_t status = 0;
  const uint64_t now = now_cycle();
  for (const auto& pipeline : m_pipelines)
    if (pipeline && now < pipeline->busy_until)
      status |= rdl::STATUS_BUSY_MASK;
  if (enabled())
    status |= rdl::STATUS_ENABLED_MASK;
  if ((error.get() & enable.get()) != 0)
    status |= rdl::STATUS_IRQ_MASK;
  return status;
}

void GrugUnit::write_cache_ctrl(uint32_t, uint32_t new_value) {
  if (new_value & rdl::CACHE_CTRL_INVALIDATE_MASK) {
    for (const auto& pipeline : m_pipelines) {
      if (pipeline) {
        pipeline->cache.invalidate_all();
        pipeline->inflight.clear();
      }
    }
  }
}

void GrugUnit::write_perf_ctrl(uint32_t, uint32_t new_value) {
  if (new_value & rdl::PERF_CTRL_CLEAR_MASK)
    clear_perf();
}

void GrugUnit::clear_perf() {
  for (size_t index :
       {rdl::PERF_REQUESTS_INDEX, rdl::PERF_RAYS_INDEX, rdl::PERF_CACHE_HITS_INDEX,
        rdl::PERF_CACHE_MISSES_INDEX, rdl::PERF_STALL_CYCLES_INDEX, rdl::PERF_ERRORS_INDEX})
    regs.reg(index).set(0);
}

void GrugUnit::soft_reset() {
  for (const auto& pipeline : m_pipelines) {
    if (pipeline) {
      pipeline->cache.invalidate_all();
      pipeline->inflight.clear();
      std::fill(pipeline->mshr_free.begin(), pipeline->mshr_free.end(), 0);
      pipeline->busy_until = 0;
    }
  }
  regs.reg(rdl::CTRL_INDEX).clear_bits(rdl::CTRL_ENABLE_MASK);
  regs.reg(rdl::STATUS_INDEX).set(0);
  regs.reg(rdl::ERROR_INDEX).set(0);
  clear_perf();
  update_irq();
}

void GrugUnit::add_perf(size_t index, uint64_t n) {
  if (n == 0)
    return;
  vp::Register& reg = regs.reg(index);
  reg.set(static_cast<uint32_t>(reg.get() + n)); // 32-bit counters wrap
}

void GrugUnit::raise_error(uint32_t error_mask, uint64_t events) {
  regs.reg(rdl::ERROR_INDEX).set_bits(error_mask);
  add_perf(rdl::PERF_ERRORS_INDEX, events);
  m_stat_errors->add(events);
  update_irq();
}

void GrugUnit::update_irq() {
  const bool level =
      (regs.find(rdl::ERROR_OFFSET)->get() & regs.find(rdl::INT_ENABLE_OFFSET)->get()) != 0;
  vp::Register& status = regs.reg(rdl::STATUS_INDEX);
  if (level)
    status.set_bits(rdl::STATUS_IRQ_MASK);
  else
    status.clear_bits(rdl::STATUS_IRQ_MASK);
  irq.write(level);
}

uint64_t GrugUnit::now_cycle() const {
  return sc_core::sc_time_stamp().value() / m_params.cycle.value();
}

uint64_t GrugUnit::to_cycle(const sc_core::sc_time& t) const {
  const uint64_t ticks = m_params.cycle.value();
  return (t.value() + ticks - 1) / ticks;
}

void GrugUnit::trace_tracks(Pipeline& pipe) {
  pipe.traced = true;
  pipe.beat_track = m_trace->track(basename(), pipe.name);
  if (m_params.mshrs == 0)
    pipe.fetch_tracks.push_back(m_trace->track(basename(), pipe.name + " fetch"));
  for (uint32_t m = 0; m < m_params.mshrs; ++m)
    pipe.fetch_tracks.push_back(m_trace->track(basename(), fmt::format("{} mshr{}", pipe.name, m)));
}

uint64_t GrugUnit::fetch_line(Pipeline& pipe, uint64_t line_address, uint64_t cycle,
                              bool& bus_error) {
  tlm::tlm_generic_payload gp;
  gp.set_command(tlm::TLM_READ_COMMAND);
  gp.set_address(line_address);
  gp.set_data_ptr(m_line.data());
  gp.set_data_length(static_cast<unsigned int>(m_line.size()));
  gp.set_streaming_width(static_cast<unsigned int>(m_line.size()));
  gp.set_byte_enable_ptr(nullptr);
  gp.set_dmi_allowed(false);
  gp.set_response_status(tlm::TLM_INCOMPLETE_RESPONSE);
  sc_core::sc_time delay = m_params.cycle * static_cast<double>(cycle) - sc_core::sc_time_stamp();
  vp::InitiatorTag::Scope who(gp, &pipe.tag);
  out->b_transport(gp, delay);
  bus_error = gp.is_response_error();
  if (bus_error)
    vp::log_warning(COMPONENT,
                    "{}: hash-table line fetch at 0x{:08x} failed: {} "
                    "(ERROR.BUS_ERROR)",
                    name(), line_address, gp.get_response_string());
  return std::max(cycle + 1, to_cycle(sc_core::sc_time_stamp() + delay));
}

void GrugUnit::check_request(const TravRequest& request) const {
  if (request.lane_count > TRAV_MAX_LANES)
    throw std::invalid_argument(std::string("grug::GrugUnit '") + name() +
                                "': request lane_count " + std::to_string(request.lane_count) +
                                " is above " + std::to_string(TRAV_MAX_LANES));
  const uint32_t lane_mask =
      request.lane_count >= 32 ? 0xFFFFFFFFu : (uint32_t{1} << request.lane_count) - 1u;
  if ((request.active_mask & ~lane_mask) != 0)
    throw std::invalid_argument(std::string("grug::GrugUnit '") + name() +
                                "': request active_mask has lanes beyond lane_count " +
                                std::to_string(request.lane_count));
  if (pipeline_index(request.source) >= GRUG_MAX_INSTANCES)
    throw std::invalid_argument(std::string("grug::GrugUnit '") + name() + "': request source " +
                                std::to_string(request.source) + " is at or above " +
                                std::to_string(GRUG_MAX_INSTANCES) +
                                " (the most cores a per_core unit serves)");
}

void GrugUnit::answer_disabled(const TravRequest& request, TravResponse& response, uint64_t arrival,
                               sc_core::sc_time& delay) {
  if (!m_warned_disabled)
    vp::log_warning(COMPONENT, "{}: grug.trav while CTRL.ENABLE is 0: every lane gets no group",
                    name());
  m_warned_disabled = true;
  for (uint32_t lane = 0; lane < request.lane_count; ++lane)
    if (request.active_mask >> lane & 1u)
      response.group[lane] = GRUG_INSN_NO_GROUP;
  delay = m_params.cycle * static_cast<double>(arrival + 1) - sc_core::sc_time_stamp();
}

void GrugUnit::prune(Pipeline& pipe, uint64_t now) {
  pipe.issue.prune(now);
  if (pipe.inflight.size() > 4096) {
    for (auto it = pipe.inflight.begin(); it != pipe.inflight.end();)
      it = it->second <= now ? pipe.inflight.erase(it) : std::next(it);
  }
}

GrugUnit::TableConfig GrugUnit::table_config() const {
  const vp::Register& config = *regs.find(rdl::CONFIG_OFFSET);
  return TableConfig{GridSize(config.field(rdl::CONFIG_GRID_LOG2_MASK)), // validated at enable
                     config.field(rdl::CONFIG_ENTRY_BYTES_MASK),
                     static_cast<CellOrder>(config.field(rdl::CONFIG_CELL_ORDER_MASK)),
                     regs.find(rdl::HASH_TABLE_BASE_OFFSET)->get(),
                     regs.find(rdl::GROUP_TABLE_BASE_OFFSET)->get()};
}

uint64_t GrugUnit::fetch_miss(Pipeline& pipe, uint64_t line_address, uint64_t at, TravTally& tally,
                              uint64_t& beat_stall, bool& bus_error) {
  uint64_t start = at;
  size_t mshr = 0;
  if (!pipe.mshr_free.empty()) {
    // Non-blocking: wait only if every MSHR is busy.
    mshr = static_cast<size_t>(std::min_element(pipe.mshr_free.begin(), pipe.mshr_free.end()) -
                               pipe.mshr_free.begin());
    if (pipe.mshr_free[mshr] > at) {
      start = pipe.mshr_free[mshr];
      beat_stall += start - at;
      tally.stalls += start - at;
    }
  }
  const uint64_t back = fetch_line(pipe, line_address, start, bus_error);
  if (__builtin_expect(m_trace != nullptr, 0)) {
    if (!pipe.traced)
      trace_tracks(pipe);
    m_trace->complete(pipe.fetch_tracks[pipe.mshr_free.empty() ? 0 : mshr],
                      bus_error ? "line fetch (bus error)" : "line fetch", start * m_cycle_ps,
                      (back - start) * m_cycle_ps, line_address, m_line.size(), &pipe.tag);
  }
  if (pipe.mshr_free.empty()) {
    beat_stall += back - start; // blocking: the pipeline waits for the line
    tally.stalls += back - start;
  } else {
    pipe.mshr_free[mshr] = back;
  }
  return back;
}

GrugUnit::LineAccess GrugUnit::access_line(Pipeline& pipe, uint64_t address, uint64_t at,
                                           TravTally& tally, uint64_t& beat_stall) {
  const uint64_t hit_latency = m_params.hit_latency;
  const HashCacheLookup r = pipe.cache.lookup(address);
  if (r.hit) {
    const auto inflight = pipe.inflight.find(r.line_address);
    if (inflight != pipe.inflight.end() && inflight->second > at) {
      ++tally.merged;
      return {r.line, r.line_address, inflight->second + hit_latency, false};
    }
    ++tally.hits;
    return {r.line, r.line_address, at + hit_latency, false};
  }
  ++tally.misses;
  bool bus_error = false;
  const uint64_t back = fetch_miss(pipe, r.line_address, at, tally, beat_stall, bus_error);
  if (bus_error) {
    ++tally.bus_errors;
    return {nullptr, r.line_address, back + hit_latency, true};
  }
  pipe.cache.fill(r.line_address, m_line.data());
  pipe.inflight[r.line_address] = back;
  return {m_line.data(), r.line_address, back + hit_latency, false};
}

uint64_t GrugUnit::trav_lane(Pipeline& pipe, const TravRequest& request, uint32_t lane,
                             const TableConfig& table, uint64_t at, TravResponse& response,
                             TravTally& tally, uint64_t& beat_stall) {
  const RayRegisters& ray = request.ray[lane];
  const float t = request.tmin[lane];
  const CellHash h = hash_cell(float_bits(project_axis(ray.origin[0], ray.direction[0], t)),
                               float_bits(project_axis(ray.origin[1], ray.direction[1], t)),
                               float_bits(project_axis(ray.origin[2], ray.direction[2], t)),
                               table.grid, table.order);
  response.cell[lane] = h.cell;
  response.errors[lane] = h.errors;
  if (h.errors & (HASH_ERR_NAN | HASH_ERR_INFINITE)) {
    ++tally.nan_inf_lanes;
    response.group[lane] = GRUG_INSN_NO_GROUP;
    return at + m_params.hit_latency;
  }
  if (h.errors & HASH_ERR_RANGE)
    ++tally.range_lanes;

  const uint64_t address = table.hash_base + uint64_t{h.cell} * table.entry_bytes;
  const LineAccess line = access_line(pipe, address, at, tally, beat_stall);
  if (line.bus_error) {
    response.group[lane] = GRUG_INSN_NO_GROUP;
    return line.ready;
  }
  const uint8_t* entry = line.bytes + (address - line.line_address);
  uint32_t index = uint32_t{entry[0]} | uint32_t{entry[1]} << 8;
  if (table.entry_bytes == 4)
    index |= uint32_t{entry[2]} << 16 | uint32_t{entry[3]} << 24;
  response.group[lane] =
      static_cast<uint32_t>(table.group_base + uint64_t{index} * sizeof(GrugGroup));
  return line.ready;
}

uint64_t GrugUnit::trav_beat(Pipeline& pipe, const TravRequest& request, const TableConfig& table,
                             uint64_t earliest, uint32_t& lane, TravResponse& response,
                             TravTally& tally, uint64_t& done) {
  constexpr uint64_t PIPE = PROJECTION_PIPELINE_DEPTH + HASH_PIPELINE_DEPTH;
  const uint64_t issue = pipe.issue.reserve(earliest, 1).first;
  const uint64_t lookup = issue + PIPE;
  uint64_t beat_stall = 0;
  uint32_t in_beat = 0;
  const uint64_t hits0 = tally.hits + tally.merged, misses0 = tally.misses;
  for (; lane < request.lane_count && in_beat < m_params.lanes; ++lane) {
    if ((request.active_mask >> lane & 1u) == 0)
      continue;
    ++in_beat;
    ++tally.rays;
    const uint64_t at = lookup + beat_stall;
    const uint64_t ready = trav_lane(pipe, request, lane, table, at, response, tally, beat_stall);
    done = std::max(done, ready);
  }
  if (beat_stall > 0)
    pipe.issue.reserve(issue + 1, beat_stall); // the frozen pipeline admits nothing meanwhile
  if (__builtin_expect(m_trace != nullptr, 0) && m_trace->wants(issue * m_cycle_ps, &pipe.tag)) {
    if (!pipe.traced)
      trace_tracks(pipe);
    const uint64_t beat_misses = tally.misses - misses0;
    m_trace->slice(pipe.beat_track, beat_misses ? "miss" : "hit", issue * m_cycle_ps,
                   (1 + beat_stall) * m_cycle_ps, &pipe.tag,
                   fmt::format("\"lanes\":{},\"hits\":{},\"misses\":{},\"stall_cycles\":{}",
                               in_beat, tally.hits + tally.merged - hits0, beat_misses,
                               beat_stall));
  }
  return issue;
}

void GrugUnit::account_request(const TravTally& tally) {
  m_stat_requests->add(1);
  m_stat_rays->add(tally.rays);
  m_stat_hits->add(tally.hits + tally.merged);
  m_stat_misses->add(tally.misses);
  m_stat_merged->add(tally.merged);
  m_stat_stall_cycles->add(tally.stalls);
  m_stat_bus_errors->add(tally.bus_errors);
  add_perf(rdl::PERF_REQUESTS_INDEX, 1);
  add_perf(rdl::PERF_RAYS_INDEX, tally.rays);
  add_perf(rdl::PERF_CACHE_HITS_INDEX, tally.hits + tally.merged);
  add_perf(rdl::PERF_CACHE_MISSES_INDEX, tally.misses);
  add_perf(rdl::PERF_STALL_CYCLES_INDEX, tally.stalls);
  if (tally.range_lanes > 0)
    raise_error(rdl::ERROR_RANGE_MASK, tally.range_lanes);
  if (tally.nan_inf_lanes > 0)
    raise_error(rdl::ERROR_NAN_INF_MASK, tally.nan_inf_lanes);
  if (tally.bus_errors > 0)
    raise_error(rdl::ERROR_BUS_ERROR_MASK, tally.bus_errors);
}

void GrugUnit::trav(const TravRequest& request, TravResponse& response, sc_core::sc_time& delay) {
  check_request(request);
  response = TravResponse{};
  const uint64_t arrival = to_cycle(sc_core::sc_time_stamp() + delay);
  const uint64_t now = now_cycle();
  if (!enabled()) {
    answer_disabled(request, response, arrival, delay);
    return;
  }

  Pipeline& pipe = pipeline_for(request.source);
  prune(pipe, now);
  const TableConfig table = table_config();
  TravTally tally;
  uint64_t done = arrival;
  uint64_t beat_earliest = arrival;
  uint32_t lane = 0;
  for (;;) {
    while (lane < request.lane_count && (request.active_mask >> lane & 1u) == 0)
      ++lane;
    if (lane == request.lane_count)
      break;
    beat_earliest = trav_beat(pipe, request, table, beat_earliest, lane, response, tally, done) + 1;
  }
  account_request(tally); // counters once per request

  pipe.busy_until = std::max(pipe.busy_until, done);
  m_stat_latency->sample(static_cast<double>(done - arrival));
  delay = m_params.cycle * static_cast<double>(done) - sc_core::sc_time_stamp();
}

} // namespace grug
