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

// `value` as a TOML basic string, quotes included: `"`, `\` and control characters escaped (newline as \n,
// others as \uXXXX), everything else (UTF-8 included) as it is. `value` must be valid UTF-8.
std::string toml_basic_string(const std::string& value);

// `text` with the string key `key` of case `id` (a key of the `[[case]]` table itself, e.g. "primary") set to
// `value`: only that value changes, in its line (the key's spelling, spacing and a comment after the value
// stay); a missing key gets its own line after the case's `id`. The result is parsed and must give back
// `value`. Throws InputError naming the problem (no such case, a value that is not a string).
std::string set_case_string(const std::string& text, const std::string& id, const std::string& key,
                            const std::string& value);

// Validates `text` with the study parser, then writes it atomically (FILE.tmp, rename).
void save_study_text_atomic(const std::string& text, const std::string& path);

}  // namespace fdvr::study
