#pragma once
// JSON form of one frame's result (one line of OUT/frames.jsonl).
#include <nlohmann/json.hpp>

#include "tidewatch/underwater/pipeline.hpp"

namespace tidewatch::underwater {

nlohmann::json to_json(const UnderwaterFrameResult& r);
nlohmann::json to_json(const ControlOutput& c, cv::Size image_size);
nlohmann::json to_json(const StageTimes& t);

}  // namespace tidewatch::underwater
