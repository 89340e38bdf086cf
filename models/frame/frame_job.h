#pragma once
/// One frame from scene file to checked answer (docs/frame.md), for `grugsim run` and anything
/// else that runs frames: compile() loads and compiles the scene (or takes it from the scene
/// cache), traces every primary ray with Embree and builds the memory image; run() runs it on
/// the platform (run_frame); verify() checks every traced ray against the native reference
/// tracer of the same algorithm and against Embree; report() puts the figures into the
/// statistics. The command line maps its flags to the run.* keys and writes the files.

#include "models/frame/frame_run.h"
#include "models/frame/secondary.h"
#include "models/platform/platform.h"
#include "scenes/agreement.h"
#include "scenes/camera.h"
#include "scenes/embree_tracer.h"
#include "scenes/grug_builder.h"
#include "scenes/kd_tracer.h"
#include "scenes/scene_compiler.h"
#include "tlm/config.h"
#include "tlm/stats.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace frame {

/// The kd-tree builder's SAH parameters (kd.*), for the baseline tree and the GrUG builder's
/// constrained tree and group subtrees alike (docs/scene.md).
scene::KdBuildParams kd_params_from(vp::Config& config);

/// The run.* keys: what frame to run and how to check it.
struct FrameSettings {
  std::string scene; ///< empty: the caller's default scene
  std::string kernel;
  bool visible_only;
  uint32_t grid;
  grug::CellOrder cell_order;
  uint32_t width, height;
  double agree_threshold;
  std::string firmware; ///< empty: the caller's default firmware
  std::string views;
  scene::KdBuildParams kd;
  bool reference;
  bool exr;      ///< depth.exr, triangle_id.exr, work.exr
  bool heatmaps; ///< heat_*.png
  uint32_t series_points;
  uint64_t max_cycles;
  std::string scene_cache;
  SecondarySettings secondary; ///< run.shadows, run.ao_rays, ...

  /// The GrUG kernels: grug and grug_bvh.
  bool grug_kernel() const { return kernel == "grug" || kernel == "grug_bvh"; }
  /// GRUG_RUN_KERNEL_* of `kernel`.
  uint32_t run_kernel() const {
    return kernel == "grug"       ? GRUG_RUN_KERNEL_GRUG
           : kernel == "bvh"      ? GRUG_RUN_KERNEL_BVH
           : kernel == "grug_bvh" ? GRUG_RUN_KERNEL_GRUG_BVH
                                  : GRUG_RUN_KERNEL_KDTREE;
  }
  /// Declares and reads the run.* and kd.* keys; vp::ConfigError naming a bad value.
  static FrameSettings from_config(vp::Config& config);
};

/// Ray-by-ray comparison of the kernels' results with the native reference tracer.
struct ReferenceCheck {
  uint64_t rays = 0;
  uint64_t matched = 0;
  std::map<std::string, uint64_t> causes;
  nlohmann::json examples = nlohmann::json::array();

  void compare(uint32_t ray, const GrugHit& sim, const GrugRayStats& sim_work,
               const scene::Hit& ref, const scene::TraceCounters& ref_work);
  double fraction() const { return rays ? static_cast<double>(matched) / rays : 1.0; }
};

/// The checks of one kind of secondary ray: its rays, their reference and Embree checks.
struct SecondaryCheck {
  uint64_t traced = 0;     ///< rays traced
  uint64_t not_traced = 0; ///< shadow rays not traced: the light behind the surface
  uint64_t occluded = 0;   ///< traced rays that an occluder stopped
  scene::TraceCounters work;
  ReferenceCheck reference;
  OcclusionAgreement embree;
};

class FrameJob {
public:
  /// The camera of the compiled scene (the view table, the command line, or framed); `spec`
  /// is the view it came from, normalised (its light, if any, is run.light's auto).
  using CameraFn =
      std::function<scene::Camera(const scene::CompiledScene&, scene::CameraSpec& spec)>;

  /// `scene_path` is the scene to load (the settings' or the caller's default).
  FrameJob(const FrameSettings& settings, std::string scene_path, platform::Platform& soc,
           vp::StatGroup& stats);
  ~FrameJob();

  /// The scene cache (run.scene_cache) or the scene compiler (the GrUG build on a second
  /// thread beside the kd-tree's), the camera, Embree's answer for every primary ray, the
  /// memory image and the scene.* statistics. std::runtime_error when run.rays=visible and no
  /// ray hits the scene.
  void compile(const CameraFn& camera_for);
  /// The frame on the platform; the per-ray outputs then keep the traced rays only.
  void run(std::shared_ptr<const cpu::ElfImage> firmware, const ProgressFn& progress,
           const FrameLimits& limits);
  /// Every traced ray against the native reference tracer (run.reference) and Embree, the
  /// secondary rays too.
  void verify();
  /// The frame's statistics (add_frame_stats), traversal.*, embree.* and reference.*.
  void report();

  const FrameSettings& settings() const { return m_s; }
  platform::Platform& platform() const { return m_soc; }
  const std::string& scene_path() const { return m_scene_path; }
  const scene::CompiledScene& compiled() const { return m_cs; }
  const scene::GrugStructure& grug() const { return m_grug; }
  /// Pixel of each traced ray (every pixel, or the visible ones with run.rays=visible).
  const std::vector<uint32_t>& traced() const { return m_traced; }
  uint64_t pixels() const { return m_all_rays.size(); }
  const FrameOutputs& outputs() const { return m_out; }
  /// The host program exited with code 0.
  bool completed() const { return m_out.exited && m_out.exit_code == 0; }
  const scene::Agreement& agreement() const { return *m_agree; }
  const ReferenceCheck& reference() const { return m_ref; }
  const scene::TraceCounters& work() const { return m_work; }
  uint64_t hit_rays() const { return m_hit_rays; }
  /// The checks of the shadow rays and of the AO rays (empty without secondary rays).
  const SecondaryCheck& secondary(RayKind kind) const { return m_sec[static_cast<size_t>(kind)]; }
  /// Completed, agreeing with Embree on at least run.agree_threshold of the rays and, when
  /// checked, matching the reference on every ray.
  bool passed() const;

private:
  FrameSettings m_s;
  std::string m_scene_path;
  platform::Platform& m_soc;
  vp::StatGroup& m_stats;
  scene::CompiledScene m_cs;
  scene::GrugStructure m_grug;
  std::vector<scene::Ray> m_all_rays;
  std::unique_ptr<scene::EmbreeTracer> m_embree;
  std::vector<scene::Hit> m_truth;
  std::vector<uint32_t> m_traced;
  std::optional<scene::MemoryImage> m_image;
  FrameOutputs m_out;
  ReferenceCheck m_ref;
  double m_ref_seconds = 0;
  std::optional<scene::Agreement> m_agree;
  scene::TraceCounters m_work;
  uint64_t m_hit_rays = 0;
  std::optional<GrugSecondary> m_block; ///< the secondary rays' block, when run.shadows/ao_rays
  SecondaryCheck m_sec[2];              ///< by RayKind

  void verify_secondary();
  void report_secondary();
};

} // namespace frame
