#pragma once
// The controllers the course benchmark flies (docs/courses.md): the paper's UDCP pipeline, the
// superpixel baseline, and going straight.
#include <memory>
#include <vector>

#include "tidewatch/baseline/config.hpp"
#include "tidewatch/baseline/training.hpp"
#include "tidewatch/baseline/water_model.hpp"
#include "tidewatch/courses/course_runner.hpp"
#include "tidewatch/underwater/config.hpp"

namespace tidewatch::courses {

/// The UDCP pipeline of paper 000 (underwater::UnderwaterPipeline) on each frame; its control output is
/// trusted unless the frame could not be processed (neutral).
std::unique_ptr<CourseController> make_udcp_controller(const underwater::UnderwaterConfig& config);

/// The superpixel baseline (baseline::SuperpixelPipeline) with a trained water model; the control part
/// (gains, stable escape, mixing) comes from `control`.
std::unique_ptr<CourseController> make_superpixel_controller(const baseline::SuperpixelConfig& config,
                                                             const baseline::WaterModel& model,
                                                             const underwater::UnderwaterConfig& control);

/// Constant setpoints: surge forward, no yaw, no heave.
std::unique_ptr<CourseController> make_straight_controller(double surge);

/// Training frames with ground-truth free masks for the superpixel model: `frames` camera views rendered
/// in courses UnderwaterWorld::course(seed + k, options) (k = 0, 1, ...; four views per course), from
/// poses drawn with std::mt19937_64(seed) at the cruise height anywhere in the channel, heading within
/// +-60 degrees of the course direction. The mask is the renderer's free_mask (range > free_distance_m).
std::vector<baseline::TrainingSample> course_training_samples(long seed, int frames, const CourseOptions& options,
                                                              const UnderwaterRenderer& renderer);

}  // namespace tidewatch::courses
