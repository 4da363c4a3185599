// Editing a study file in place: one case's table is replaced, appended or removed as text, so the rest of
// the file (the author's comments, key order, blank lines, other cases) stays byte for byte. toml++ cannot
// write a document back with its comments; a whole-file rewrite lost them and reordered keys.
//
// A case's block is its `[[case]]` line up to the next `[[case]]` line (or the end), less the comment and
// blank lines just before that next header: those introduce the next case ("# ---- stenosis ----").
#pragma once

#include <string>

#include "app/study/study_file.h"

namespace fdvr::study {

// The case as a `[[case]]` block (with its `[case.*]` sub-tables), in the study file format.
std::string case_block(const Case& c);

// `text` with the block of case `id` replaced by `block` (empty: removed); appended when `id` is empty or
// not found. Throws InputError when `id` is given but the text has no such case and `block` is empty.
std::string splice_case(const std::string& text, const std::string& id, const std::string& block);

// Validates `text` with the study parser, then writes it atomically (FILE.tmp, rename).
void save_study_text_atomic(const std::string& text, const std::string& path);

}  // namespace fdvr::study
