#pragma once
// Private to pipeline: certificate.json as a JSON value, for report.json's
// certificate section.

#include <nlohmann/json.hpp>

#include "nde5d/pipeline/certificate_report.hpp"

namespace nde5d::pipeline {

/// Keys in certificate.json's order (see certificate_report_text).
nlohmann::ordered_json certificate_json(const motion::Certificate& certificate,
                                        const motion::SafetyOptions& options);

}  // namespace nde5d::pipeline
