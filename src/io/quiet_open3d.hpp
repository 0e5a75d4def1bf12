#pragma once
// Private to io: Open3D prints its own warnings (and rply its aborts) on
// malformed files; nde5d reports them as one FileError instead.

#include <open3d/utility/Logging.h>

namespace nde5d::io {

/// Sets Open3D's process-wide verbosity to Error for its lifetime.
class QuietOpen3D {
 public:
  QuietOpen3D() : ctx_(open3d::utility::VerbosityLevel::Error) { ctx_.Enter(); }
  QuietOpen3D(const QuietOpen3D&) = delete;
  QuietOpen3D& operator=(const QuietOpen3D&) = delete;
  ~QuietOpen3D() { ctx_.Exit(); }

 private:
  open3d::utility::VerbosityContextManager ctx_;
};

}  // namespace nde5d::io
