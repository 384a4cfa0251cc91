// Bindings of the ego-motion stage (cpp/include/fmcwtrack/ego/): batch functions over frames.
#include <pybind11/stl.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "common.hpp"
#include "fmcwtrack/ego/ego_motion.hpp"
#include "fmcwtrack/ego/ego_params.hpp"
#include "fmcwtrack/ego/ego_pipeline.hpp"
#include "track_arrays.hpp"

namespace fmcwtrack::bindings {

namespace {

using StageParams = EgoMotionStage::Params;
using F64 = py::array_t<double, py::array::c_style | py::array::forcecast>;
using I64 = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>;

// Frame boundaries: offsets[0] = 0 <= ... <= offsets[F] = n_plots.
std::size_t check_offsets(const I64& offsets, std::size_t n_plots) {
  if (offsets.ndim() != 1 || offsets.size() < 1)
    raise_status(Status::invalid("offsets", "must be 1-D with at least one entry"));
  const std::int64_t* o = offsets.data();
  const std::size_t nf = static_cast<std::size_t>(offsets.size()) - 1;
  if (o[0] != 0 || o[nf] != static_cast<std::int64_t>(n_plots))
    raise_status(Status::invalid("offsets", "must start at 0 and end at the number of plots"));
  for (std::size_t f = 0; f < nf; ++f)
    if (o[f + 1] < o[f]) raise_status(Status::invalid("offsets", "must not decrease"));
  return nf;
}

std::size_t check_same(const F64& a, const F64& b, const F64& c) {
  if (a.ndim() != 1 || b.ndim() != 1 || c.ndim() != 1 || a.size() != b.size() ||
      a.size() != c.size())
    raise_status(Status::invalid("x, y, velocity", "must be 1-D arrays of one length"));
  return static_cast<std::size_t>(a.size());
}

std::vector<Plot> make_plots(const F64& x, const F64& y, const F64& v) {
  const std::size_t n = static_cast<std::size_t>(x.size());
  std::vector<Plot> plots(n);
  for (std::size_t i = 0; i < n; ++i) {
    plots[i].x_m = static_cast<float>(x.data()[i]);
    plots[i].y_m = static_cast<float>(y.data()[i]);
    plots[i].velocity_mps = static_cast<float>(v.data()[i]);
  }
  return plots;
}

std::size_t max_frame_size(const I64& offsets) {
  std::int64_t m = 2;
  for (py::ssize_t f = 0; f + 1 < offsets.size(); ++f)
    m = std::max(m, offsets.data()[f + 1] - offsets.data()[f]);
  return static_cast<std::size_t>(m);
}

// ---- EgoPipeline (ego_pipeline.hpp): clustering + tracking for a radar that may move.
class PyEgoPipeline {
 public:
  PyEgoPipeline(const EgoParams& ego, const ClusterParams& cluster, const TrackerCapacity& capacity,
                const TrackerParams& track, std::size_t max_plots) {
    config_.cluster.max_plots = max_plots;
    config_.cluster.max_clusters = capacity.max_clusters;
    config_.track = capacity;
    check(pipeline_.configure(config_, ego, cluster, track), "EgoPipeline");
    frame_.configure(config_);
  }

  py::dict step(const F64& x, const F64& y, const F64& v, const F64& a, double time_s,
                py::object ego) {
    const std::size_t n = check_same(x, y, v);
    if (a.ndim() != 1 || static_cast<std::size_t>(a.size()) != n)
      raise_status(Status::invalid("amplitude", "must be 1-D, one per plot"));
    if (n > config_.cluster.max_plots)
      raise_status(Status(StatusCode::kCapacityExceeded, "detections",
                          "more plots in one frame than max_plots"));
    plots_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      plots_[i].x_m = static_cast<float>(x.data()[i]);
      plots_[i].y_m = static_cast<float>(y.data()[i]);
      plots_[i].velocity_mps = static_cast<float>(v.data()[i]);
      plots_[i].amplitude_db = static_cast<float>(a.data()[i]);
    }
    EgoMotion e;
    const EgoMotion* ep = nullptr;
    if (!ego.is_none()) {
      const auto t = ego.cast<std::vector<double>>();
      if (t.size() != 3) raise_status(Status::invalid("ego", "must be (vx, vy, yaw_rate)"));
      e.vx_mps = static_cast<float>(t[0]);
      e.vy_mps = static_cast<float>(t[1]);
      e.yaw_rate_rad_per_s = static_cast<float>(t[2]);
      ep = &e;
    }
    Status s;
    {
      py::gil_scoped_release release;
      s = pipeline_.step(plots_.data(), n, time_s, ep, &frame_);
    }
    check(s, "EgoPipeline.step");
    return result(n);
  }

  void reset() { pipeline_.reset(); }

 private:
  py::dict result(std::size_t n) const {
    py::array_t<bool> plot_moving(static_cast<py::ssize_t>(n));
    py::array_t<bool> plot_moving_doppler(static_cast<py::ssize_t>(n));
    py::array_t<std::int32_t> labels(static_cast<py::ssize_t>(n));
    py::array_t<double> vc(static_cast<py::ssize_t>(n));
    for (std::size_t i = 0; i < n; ++i) {
      const bool in = i < frame_.moving.size();
      plot_moving.mutable_at(i) = in && frame_.moving[i] != 0;
      plot_moving_doppler.mutable_at(i) =
          i < frame_.moving_doppler.size() && frame_.moving_doppler[i] != 0;
      labels.mutable_at(i) = i < frame_.clusters.labels.size() ? frame_.clusters.labels[i] : -1;
      vc.mutable_at(i) = plots_[i].velocity_mps;
    }
    const EgoFrame& ef = frame_.ego;
    py::dict ego;
    ego["vx"] = ef.ego.vx_mps;
    ego["vy"] = ef.ego.vy_mps;
    ego["yaw_rate"] = ef.ego.yaw_rate_rad_per_s;
    ego["valid"] = ef.ego_valid;
    ego["estimated"] = ef.ego_estimated;
    ego["inliers"] = ef.fit.inliers;
    ego["unreliable"] = ef.fit.unreliable();
    ego["pose"] = py::make_tuple(ef.pose.x_m, ef.pose.y_m, ef.pose.yaw_rad);
    ego["moving_plots"] = ef.separation.moving;
    py::dict d = track_arrays(frame_.tracks);
    d["plot_moving"] = plot_moving;
    d["plot_moving_doppler"] = plot_moving_doppler;
    d["labels"] = labels;
    d["compensated_velocity"] = vc;
    d["ego"] = ego;
    return d;
  }

  EgoPipelineConfig config_{};
  EgoPipeline pipeline_{};
  EgoPipelineFrame frame_{};
  std::vector<Plot> plots_;
};

}  // namespace

void register_ego(py::module_& m) {
  py::class_<EgoParams> p(m, "EgoParams", R"doc(
Tunables of the ego-motion area (static/moving separation, ego-velocity fit and filter, moving
flags and the filter frame for a moving radar), as one flat struct. Defaults are the C++ defaults; see docs/ego.md.)doc");
  p.def(py::init<>());
#define FMCWTRACK_EGO_FIELD(name, member, doc)           \
  p.def_property(                                        \
      name, [](const EgoParams& q) { return q.member; }, \
      [](EgoParams& q, decltype(EgoParams{}.member) value) { q.member = value; }, doc)
  FMCWTRACK_EGO_FIELD("delta_v0_mps", motion.separation.delta_v0_mps,
                      "Moving threshold of eq. (12) for a static radar (m/s).");
  FMCWTRACK_EGO_FIELD("delta_v_per_speed", motion.separation.delta_v_per_speed,
                      "Growth of delta_v with |ego speed| (m/s per m/s).");
  FMCWTRACK_EGO_FIELD("delta_v_per_tangential", motion.separation.delta_v_per_tangential,
                      "Growth of delta_v with the ego speed across the line of sight.");
  FMCWTRACK_EGO_FIELD("delta_v_per_sigma", motion.separation.delta_v_per_sigma,
                      "Growth of delta_v with the estimated ego velocity's standard deviation "
                      "along the line of sight (sigmas).");
  FMCWTRACK_EGO_FIELD("ransac_iterations", motion.estimation.ransac_iterations,
                      "Number of RANSAC minimal samples (fixed).");
  FMCWTRACK_EGO_FIELD("ransac_inlier_threshold_mps", motion.estimation.ransac_inlier_threshold_mps,
                      "Inlier when |V_r - V_static| is below this (m/s).");
  FMCWTRACK_EGO_FIELD("ransac_min_pair_sine", motion.estimation.ransac_min_pair_sine,
                      "Skip sample pairs with |sin(az_i - az_j)| below this.");
  FMCWTRACK_EGO_FIELD("ransac_seed", motion.estimation.ransac_seed,
                      "PRNG seed, re-used every frame.");
  FMCWTRACK_EGO_FIELD("min_inliers", motion.estimation.min_inliers, "Fewer inliers: unreliable.");
  FMCWTRACK_EGO_FIELD("min_inlier_fraction", motion.estimation.min_inlier_fraction,
                      "Lower inlier fraction: unreliable.");
  FMCWTRACK_EGO_FIELD("max_condition", motion.estimation.max_condition,
                      "Larger condition number (poor azimuth spread): unreliable.");
  FMCWTRACK_EGO_FIELD("min_directions", motion.estimation.min_directions,
                      "Fewer distinct inlier directions: unreliable.");
  FMCWTRACK_EGO_FIELD("direction_gap_rad", motion.estimation.direction_gap_rad,
                      "Inlier azimuths further apart than this are distinct directions (rad).");
  FMCWTRACK_EGO_FIELD("covariance_sigma_floor_mps", motion.estimation.covariance_sigma_floor_mps,
                      "Lower bound of the fit's residual sigma in its covariance (m/s).");
  FMCWTRACK_EGO_FIELD("filter_accel_sigma_mps2", motion.filter.accel_sigma_mps2,
                      "Ego-velocity filter: 1-sigma velocity change per second (m/s^2).");
  FMCWTRACK_EGO_FIELD("filter_gate", motion.filter.gate,
                      "Chi-square (2 dof) gate on the innovation.");
  FMCWTRACK_EGO_FIELD("filter_max_rejects", motion.filter.max_rejects,
                      "Consecutive gated fits before the filter re-initialises.");
  FMCWTRACK_EGO_FIELD("estimate_from_radar", motion.estimate_from_radar,
                      "Estimate the ego motion from the plots when none is given.");
  FMCWTRACK_EGO_FIELD("smooth", motion.smooth, "Filter the estimated ego velocity over frames.");
  FMCWTRACK_EGO_FIELD("moving_min_ego_speed_mps", tracking.moving_min_ego_speed_mps,
                      "Slower radar: tracks keep the tracker's own moving flag (m/s).");
  FMCWTRACK_EGO_FIELD("claim_margin_m", tracking.claim_margin_m,
                      "Unclaimed plots within this distance of a confirmed moving track's box "
                      "count as moving (m; < 0: off).");
  FMCWTRACK_EGO_FIELD("moving_alpha", tracking.moving.alpha,
                      "EMA gain of a track's moving evidence.");
  FMCWTRACK_EGO_FIELD("moving_on_fraction", tracking.moving.on_fraction,
                      "Smoothed evidence at which the moving flag turns on.");
  FMCWTRACK_EGO_FIELD("moving_off_fraction", tracking.moving.off_fraction,
                      "Smoothed evidence at which the moving flag turns off.");
  FMCWTRACK_EGO_FIELD("moving_velocity_alpha", tracking.moving.velocity_alpha,
                      "EMA gain of a track's ground velocity for the moving evidence.");
  FMCWTRACK_EGO_FIELD("moving_ground_speed_mps", tracking.moving.moving_speed_mps,
                      "Smoothed ground speed above which speed is moving evidence (m/s).");
  FMCWTRACK_EGO_FIELD("doppler_sigma_mps", tracking.moving.doppler_sigma_mps,
                      "Sigma of the Doppler consistency statistic D (m/s).");
  FMCWTRACK_EGO_FIELD("doppler_veto", tracking.moving.doppler_veto,
                      "D at or above: the track's speed is not moving evidence.");
  FMCWTRACK_EGO_FIELD("doppler_veto_moving", tracking.moving.doppler_veto_moving,
                      "D at or above: a track already moving loses its speed evidence "
                      "(>= doppler_veto).");
  FMCWTRACK_EGO_FIELD("activity_alpha", tracking.moving.activity_alpha,
                      "EMA gain of a track's Doppler activity (mean compensated vr^2).");
  FMCWTRACK_EGO_FIELD("activity_min_plots", tracking.moving.activity_min_plots,
                      "Plots a track must have shown before its Doppler activity counts.");
  FMCWTRACK_EGO_FIELD("moving_velocity_significance", tracking.moving.velocity_significance,
                      "v^T P_v^-1 v a track's smoothed ground velocity needs to count as fast, "
                      "P_v the tracker's velocity covariance (0: off).");
  FMCWTRACK_EGO_FIELD("activity_latch", tracking.moving.activity_latch,
                      "A track already moving stays moving on speed and consistency alone.");
  FMCWTRACK_EGO_FIELD("doppler_mean_alpha", tracking.moving.mean_alpha,
                      "Per-frame forgetting of a track's decayed mean compensated Doppler.");
  FMCWTRACK_EGO_FIELD("doppler_mean_significance", tracking.moving.mean_significance,
                      "z^2 of a track's mean compensated Doppler against static needed as "
                      "moving evidence (0: off).");
  FMCWTRACK_EGO_FIELD("doppler_mean_min_mps", tracking.moving.mean_min_mps,
                      "|mean compensated Doppler| a track needs for that evidence (m/s).");
  FMCWTRACK_EGO_FIELD("activity_rms_mps", tracking.moving.activity_rms_mps,
                      "RMS compensated Doppler above which a track is Doppler-active (m/s).");
  p.def_property(
      "filter_frame",
      [](const EgoParams& q) {
        return std::string(q.tracking.filter_frame == FilterFrame::kWorld ? "world" : "radar");
      },
      [](EgoParams& q, const std::string& v) {
        if (v == "world")
          q.tracking.filter_frame = FilterFrame::kWorld;
        else if (v == "radar")
          q.tracking.filter_frame = FilterFrame::kRadar;
        else
          raise_status(Status::invalid("filter_frame", "must be 'world' or 'radar'"));
      },
      "Where the tracker's filter lives for a moving radar: 'world' or 'radar'.");
#undef FMCWTRACK_EGO_FIELD
  p.def(
      "validate", [](const EgoParams& q) { check(q.validate(), "EgoParams"); },
      "Raises StatusError naming the first invalid field.");

  m.def(
      "ego_estimate",
      [](const F64& x, const F64& y, const F64& v, const I64& offsets, const F64& times,
         EgoParams ep) {
        StageParams params = ep.motion;
        const std::size_t n = check_same(x, y, v);
        const std::size_t nf = check_offsets(offsets, n);
        if (times.ndim() != 1 || static_cast<std::size_t>(times.size()) != nf)
          raise_status(Status::invalid("times", "needs one time per frame"));
        params.estimate_from_radar = true;
        EgoMotionStage stage;
        EgoMotionStage::Config cfg;
        cfg.max_plots = max_frame_size(offsets);
        check(stage.configure(cfg, params), "EgoParams");
        std::vector<Plot> plots = make_plots(x, y, v);
        const auto nfs = static_cast<py::ssize_t>(nf);
        py::array_t<double> vx(nfs), vy(nfs), fvx(nfs), fvy(nfs), rms(nfs), cond(nfs);
        py::array_t<std::int64_t> inl(nfs), used(nfs), skipped(nfs), flags(nfs);
        py::array_t<bool> valid(nfs), unreliable(nfs), gated(nfs);
        Status status;
        std::size_t bad_frame = 0;
        {
          py::gil_scoped_release release;
          for (std::size_t f = 0; f < nf; ++f) {
            const auto b = static_cast<std::size_t>(offsets.data()[f]);
            const auto e = static_cast<std::size_t>(offsets.data()[f + 1]);
            EgoFrame out;
            status =
                stage.process(times.data()[f], nullptr, plots.data() + b, e - b, nullptr, &out);
            if (!status.is_ok()) {
              bad_frame = f;
              break;
            }
            vx.mutable_data()[f] = out.ego.vx_mps;
            vy.mutable_data()[f] = out.ego.vy_mps;
            fvx.mutable_data()[f] = out.fit.vx_mps;
            fvy.mutable_data()[f] = out.fit.vy_mps;
            rms.mutable_data()[f] = out.fit.residual_rms_mps;
            cond.mutable_data()[f] = out.fit.condition;
            inl.mutable_data()[f] = out.fit.inliers;
            used.mutable_data()[f] = out.fit.used;
            skipped.mutable_data()[f] = out.fit.skipped;
            flags.mutable_data()[f] = out.fit.flags;
            valid.mutable_data()[f] = out.ego_valid;
            unreliable.mutable_data()[f] = out.fit.unreliable();
            gated.mutable_data()[f] = out.filtered.gated;
          }
        }
        if (!status.is_ok()) check(status, "frame index " + std::to_string(bad_frame));
        py::dict d;
        d["vx"] = vx;
        d["vy"] = vy;
        d["fit_vx"] = fvx;
        d["fit_vy"] = fvy;
        d["residual_rms"] = rms;
        d["condition"] = cond;
        d["inliers"] = inl;
        d["used"] = used;
        d["skipped"] = skipped;
        d["flags"] = flags;
        d["valid"] = valid;
        d["unreliable"] = unreliable;
        d["gated"] = gated;
        return d;
      },
      py::arg("x"), py::arg("y"), py::arg("velocity"), py::arg("offsets"), py::arg("times"),
      py::arg("params"),
      "Ego velocity per frame from the plots (RANSAC + least squares, then the filter when "
      "params.smooth). Frame f holds plots offsets[f]:offsets[f+1]. Returns a dict of arrays.");

  m.def(
      "ego_separate_static",
      [](const F64& x, const F64& y, const F64& v, const I64& offsets, const F64& ego_vx,
         const F64& ego_vy, const EgoParams& ep) {
        const StageParams& params = ep.motion;
        const std::size_t n = check_same(x, y, v);
        const std::size_t nf = check_offsets(offsets, n);
        if (ego_vx.ndim() != 1 || ego_vy.ndim() != 1 ||
            static_cast<std::size_t>(ego_vx.size()) != nf ||
            static_cast<std::size_t>(ego_vy.size()) != nf)
          raise_status(Status::invalid("ego", "needs one (vx, vy) per frame"));
        StaticSeparator sep;
        check(sep.configure(params.separation), "EgoParams");
        std::vector<Plot> plots = make_plots(x, y, v);
        std::vector<std::uint8_t> mask(n);
        Status status;
        std::size_t bad_frame = 0;
        {
          py::gil_scoped_release release;
          for (std::size_t f = 0; f < nf; ++f) {
            const auto b = static_cast<std::size_t>(offsets.data()[f]);
            const auto e = static_cast<std::size_t>(offsets.data()[f + 1]);
            EgoMotion ego;
            ego.vx_mps = static_cast<float>(ego_vx.data()[f]);
            ego.vy_mps = static_cast<float>(ego_vy.data()[f]);
            status = sep.process(ego, plots.data() + b, e - b, mask.data() + b, nullptr);
            if (!status.is_ok()) {
              bad_frame = f;
              break;
            }
          }
        }
        if (!status.is_ok()) check(status, "frame index " + std::to_string(bad_frame));
        py::array_t<double> vc(static_cast<py::ssize_t>(n));
        py::array_t<bool> moving(static_cast<py::ssize_t>(n));
        for (std::size_t i = 0; i < n; ++i) {
          vc.mutable_data()[i] = plots[i].velocity_mps;
          moving.mutable_data()[i] = mask[i] != 0;
        }
        return py::make_tuple(vc, moving);
      },
      py::arg("x"), py::arg("y"), py::arg("velocity"), py::arg("offsets"), py::arg("ego_vx"),
      py::arg("ego_vy"), py::arg("params"),
      "Compensated radial velocities (V_r - V_static) and the moving mask (eq. 12), per frame.");

  m.def(
      "ego_integrate_poses",
      [](const F64& time, const F64& vx, const F64& vy, const F64& yaw_rate) {
        const auto n = time.size();
        if (time.ndim() != 1 || vx.size() != n || vy.size() != n || yaw_rate.size() != n)
          raise_status(Status::invalid("time, vx, vy, yaw_rate", "must be 1-D of one length"));
        py::array_t<double> px(n), py_(n), yaw(n);
        DeadReckoner integ;
        for (py::ssize_t k = 0; k < n; ++k) {
          EgoMotion ego;
          ego.vx_mps = static_cast<float>(vx.data()[k]);
          ego.vy_mps = static_cast<float>(vy.data()[k]);
          ego.yaw_rate_rad_per_s = static_cast<float>(yaw_rate.data()[k]);
          Pose2 pose;
          const Status s = integ.step(time.data()[k], ego, &pose);
          if (!s.is_ok()) check(s, "row " + std::to_string(k));
          px.mutable_data()[k] = pose.x_m;
          py_.mutable_data()[k] = pose.y_m;
          yaw.mutable_data()[k] = pose.yaw_rad;
        }
        return py::make_tuple(px, py_, yaw);
      },
      py::arg("time"), py::arg("vx"), py::arg("vy"), py::arg("yaw_rate"),
      "Radar poses (x, y, yaw) per frame, integrated exactly for the mean twist of each interval.");

  auto transform = [](bool world) {
    return [world](const F64& x, const F64& y, const F64& pose_x, const F64& pose_y,
                   const F64& pose_yaw) {
      const auto n = x.size();
      if (y.size() != n || pose_x.size() != n || pose_y.size() != n || pose_yaw.size() != n)
        raise_status(Status::invalid("x, y, pose", "must have one length"));
      py::array_t<double> ox(n), oy(n);
      for (py::ssize_t i = 0; i < n; ++i) {
        const Pose2 pose{pose_x.data()[i], pose_y.data()[i], pose_yaw.data()[i]};
        float a = 0.0f, b = 0.0f;
        const auto xi = static_cast<float>(x.data()[i]);
        const auto yi = static_cast<float>(y.data()[i]);
        if (world)
          to_world(pose, xi, yi, &a, &b);
        else
          to_radar(pose, xi, yi, &a, &b);
        ox.mutable_data()[i] = a;
        oy.mutable_data()[i] = b;
      }
      return py::make_tuple(ox, oy);
    };
  };
  m.def("ego_to_world", transform(true), py::arg("x"), py::arg("y"), py::arg("pose_x"),
        py::arg("pose_y"), py::arg("pose_yaw"),
        "Radar-frame points -> world frame, one pose per point.");
  m.def("ego_to_radar", transform(false), py::arg("x"), py::arg("y"), py::arg("pose_x"),
        py::arg("pose_y"), py::arg("pose_yaw"),
        "World-frame points -> radar frame, one pose per point.");

  py::class_<PyEgoPipeline>(m, "EgoPipeline", R"doc(
Clustering and tracking for a radar that may move (cpp/include/fmcwtrack/ego/ego_pipeline.hpp):
ego motion -> compensation and eq. (12) -> clustering -> tracking (filter in the world or radar
frame) -> radar- and world-frame outputs, moving flags. With no ego motion it gives exactly the
tracker's static-radar result.)doc")
      .def(py::init<const EgoParams&, const ClusterParams&, const TrackerCapacity&,
                    const TrackerParams&, std::size_t>(),
           py::arg("ego_params"), py::arg("cluster_params"), py::arg("capacity"),
           py::arg("track_params"), py::arg("max_plots") = 4096)
      .def("step", &PyEgoPipeline::step, py::arg("x"), py::arg("y"), py::arg("velocity"),
           py::arg("amplitude"), py::arg("time"), py::arg("ego") = py::none(),
           "One frame of plots; ego (vx, vy, yaw_rate) or None. Returns a dict of arrays.")
      .def("reset", &PyEgoPipeline::reset);
}

}  // namespace fmcwtrack::bindings
