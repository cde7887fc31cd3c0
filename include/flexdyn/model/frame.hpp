// Frames: named placements attached to a joint (links, fixed joints, the
// joint frames themselves, user operational frames).
#pragma once
#include <string>

#include "flexdyn/spatial/se3.hpp"

namespace flexdyn {

enum class FrameType { Joint, FixedJoint, Body, Operational };

inline const char* frame_type_name(FrameType t) {
  switch (t) {
    case FrameType::Joint: return "joint";
    case FrameType::FixedJoint: return "fixed_joint";
    case FrameType::Body: return "body";
    case FrameType::Operational: return "operational";
  }
  return "?";
}

template <typename S>
struct FrameTpl {
  std::string name;
  int parent_joint = 0;   ///< joint whose frame this frame moves with
  int parent_frame = 0;   ///< frame it was attached under (for tree display)
  SE3Tpl<S> placement;    ///< placement in the parent joint's frame
  FrameType type = FrameType::Operational;

  template <typename T>
  FrameTpl<T> cast() const {
    FrameTpl<T> f;
    f.name = name;
    f.parent_joint = parent_joint;
    f.parent_frame = parent_frame;
    f.placement = placement.template cast<T>();
    f.type = type;
    return f;
  }
};

}  // namespace flexdyn
