#pragma once
// The fixed parts of DIR/report.html: its style sheet and the script that draws the figures
// from the embedded data (a <script type="application/json" id="report-data">) with the
// inlined plotting library (Plotly, global `Plotly`). See HtmlReport.hpp.

namespace hemoloop::io::report_page {

extern const char* const kStyle;
extern const char* const kScript;

}  // namespace hemoloop::io::report_page
