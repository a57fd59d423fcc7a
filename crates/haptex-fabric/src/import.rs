//! The CSV import of a lab's KES-F values (layout in `fabrics/FORMAT.md`): one
//! `haptex-fabric/1` file per row, validated like any other file.

use crate::fabric::{FabricError, chain, name_ok, parse_fabric};
use crate::key::{KesKey, Shape};
use std::collections::{BTreeMap, BTreeSet};

/// Columns of the CSV import.
const CSV_SCALARS: [&str; 7] = ["W", "T0", "TM", "LC", "WC", "RC", "name"];

/// What every row of an import shares: the file named in messages, the command-line
/// citation and license, and whether empty cells are estimated.
struct RowOptions<'a> {
    file: &'a str,
    citation: Option<&'a str>,
    license: Option<&'a str>,
    estimate: bool,
}

/// The CSV header, checked: its problems fail the import before any row is read.
fn read_header(rdr: &mut csv::Reader<&[u8]>, file: &str) -> Result<csv::StringRecord, FabricError> {
    let headers = rdr
        .headers()
        .map_err(|e| FabricError::Invalid {
            issues: vec![format!("{file}: header: {e}")],
        })?
        .clone();
    let issues = check_header(&headers, file);
    if !issues.is_empty() {
        return Err(FabricError::Invalid { issues });
    }
    Ok(headers)
}

/// A cell's text, or the command-line value when the cell is empty.
fn cell_or(c: String, default: Option<&str>) -> String {
    if c.is_empty() {
        default.unwrap_or("").to_string()
    } else {
        c
    }
}

/// The text of an imported file up to and including its `[params]` line.
fn file_head(
    cell: &dyn Fn(&str) -> String,
    name: &str,
    file: &str,
    cit: &str,
    lic: &str,
) -> String {
    let mut t = String::new();
    t.push_str("# Imported from a CSV of KES-F values by `haptex fabric import`; see FORMAT.md.\n");
    t.push_str("format = \"haptex-fabric/1\"\n");
    t.push_str(&format!("name = {name:?}\nkind = {:?}\n", cell("kind")));
    let desc = {
        let d = cell("description");
        if d.is_empty() {
            format!("{name} (imported from {file})")
        } else {
            d
        }
    };
    t.push_str(&format!(
        "description = {desc:?}\n\n[source]\ncitation = {cit:?}\nlicense = {lic:?}\n"
    ));
    let notes = cell("notes");
    if !notes.is_empty() {
        t.push_str(&format!("notes = {notes:?}\n"));
    }
    t.push_str("\n[params]\n");
    t
}

/// The parameters of a row (`src` their source): the cells read, then the empty ones
/// estimated with `estimate` (an issue of the row `tag` each without it). `None` when
/// the row has an issue.
fn row_params(
    cell: &dyn Fn(&str) -> String,
    col: &dyn Fn(&str) -> Option<usize>,
    tag: &str,
    src: &str,
    estimate: bool,
    issues: &mut Vec<String>,
) -> Option<BTreeMap<&'static str, crate::estimate::Entry>> {
    let (mut params, empty, bad) = read_cells(cell, col, tag, src, estimate, issues);
    if !estimate && !empty.is_empty() {
        for h in &empty {
            if cell(h).is_empty() {
                issues.push(format!(
                    "{tag}: column '{h}': empty; fill it or use --estimate"
                ));
            }
        }
        return None;
    }
    if bad {
        return None;
    }
    if estimate && let Err(e) = crate::estimate::fill(&mut params, &cell("kind")) {
        issues.push(format!("{tag}: {}", chain(&e)));
        return None;
    }
    Some(params)
}

/// One row (number `row`) of the CSV: its name and file text, validated like any other
/// file, or `None` when it is blank or has issues (pushed to `issues`). `names` are the
/// names taken by the rows before.
fn import_row(
    rec: &csv::StringRecord,
    row: usize,
    col: &dyn Fn(&str) -> Option<usize>,
    opt: &RowOptions,
    names: &mut BTreeSet<String>,
    issues: &mut Vec<String>,
) -> Option<(String, String)> {
    let file = opt.file;
    if rec.iter().all(|c| c.is_empty()) {
        return None;
    }
    let cell = |h: &str| col(h).and_then(|i| rec.get(i)).unwrap_or("").to_string();
    let name = cell("name");
    let tag = format!("{file}: row {row} ({name})");
    if !name_ok(&name) || !names.insert(name.clone()) {
        issues.push(format!(
            "{tag}: column 'name': must be lowercase-hyphenated and unique (value {name:?})"
        ));
        return None;
    }
    let cit = cell_or(cell("citation"), opt.citation);
    let lic = cell_or(cell("license"), opt.license);
    if cit.is_empty() || lic.is_empty() {
        issues.push(format!(
            "{tag}: no citation or license (give the columns or --citation/--license)"
        ));
        return None;
    }
    let mut t = file_head(&cell, &name, file, &cit, &lic);
    let src = format!("{file}, row {row}");
    let params = row_params(&cell, col, &tag, &src, opt.estimate, issues)?;
    write_params(&mut t, &params, &tag, issues);
    match parse_fabric(&t, &format!("{file}: row {row} ({name})"), &name, "import") {
        Ok(_) => Some((name, t)),
        Err(FabricError::Invalid { issues: i }) => {
            issues.extend(i);
            None
        }
        Err(e) => {
            issues.push(chain(&e));
            None
        }
    }
}

/// Import a plain CSV of KES-F values (layout in `FORMAT.md`): returns the TOML texts by
/// name. Every cell given is imported as measured. Without `estimate` every cell is
/// required; with it the empty ones are filled by the estimation rules of `FORMAT.md`
/// (identities as converted, the rest estimated, each with its rule). All-or-nothing: any
/// error fails the whole import.
pub fn import_csv(
    text: &str,
    file: &str,
    citation: Option<&str>,
    license: Option<&str>,
    estimate: bool,
) -> Result<Vec<(String, String)>, FabricError> {
    let mut rdr = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(text.trim_start_matches('\u{feff}').as_bytes());
    let headers = read_header(&mut rdr, file)?;
    let col = |h: &str| headers.iter().position(|x| x == h);
    let opt = RowOptions {
        file,
        citation,
        license,
        estimate,
    };
    let mut issues = Vec::new();
    let mut out = Vec::new();
    let mut names = BTreeSet::new();
    for (ri, rec) in rdr.records().enumerate() {
        let row = ri + 2;
        match rec {
            Ok(rec) => {
                if let Some(named) = import_row(&rec, row, &col, &opt, &mut names, &mut issues) {
                    out.push(named);
                }
            }
            Err(e) => issues.push(format!("{file}: row {row}: {e}")),
        }
    }
    if issues.is_empty() {
        Ok(out)
    } else {
        Err(FabricError::Invalid { issues })
    }
}

/// The problems of a CSV header: unknown or duplicate columns, required ones missing.
fn check_header(headers: &csv::StringRecord, file: &str) -> Vec<String> {
    let mut issues = Vec::new();
    let known = |h: &str| -> bool {
        CSV_SCALARS.contains(&h)
            || [
                "kind",
                "description",
                "citation",
                "license",
                "notes",
                "MIU",
                "MMD",
                "SMD",
            ]
            .contains(&h)
            || KesKey::ALL.iter().any(|k| {
                k.shape() != Shape::Scalar && (h == format!("{k}_warp") || h == format!("{k}_weft"))
            })
    };
    let mut seen = std::collections::BTreeSet::new();
    for h in headers.iter() {
        if !known(h) {
            issues.push(format!("{file}: header: unknown column '{h}'"));
        }
        if !seen.insert(h.to_string()) {
            issues.push(format!("{file}: header: duplicate column '{h}'"));
        }
    }
    let col = |h: &str| headers.iter().position(|x| x == h);
    let mut required: Vec<String> = vec![
        "name".into(),
        "kind".into(),
        "W".into(),
        "T0".into(),
        "TM".into(),
        "LC".into(),
        "WC".into(),
        "RC".into(),
    ];
    for k in KesKey::ALL
        .iter()
        .filter(|k| k.shape() == Shape::Directional)
    {
        required.push(format!("{k}_warp"));
        required.push(format!("{k}_weft"));
    }
    for r in &required {
        if col(r).is_none() {
            issues.push(format!("{file}: header: required column '{r}' missing"));
        }
    }
    for s in ["MIU", "MMD", "SMD"] {
        if col(s).is_none()
            && (col(&format!("{s}_warp")).is_none() || col(&format!("{s}_weft")).is_none())
        {
            issues.push(format!(
                "{file}: header: column '{s}' (or '{s}_warp' and '{s}_weft') missing"
            ));
        }
    }
    issues
}

/// The `[params]` lines of an imported file, in file order; a parameter with no value
/// after the estimation rules is an issue of the row `tag`.
fn write_params(
    t: &mut String,
    params: &BTreeMap<&'static str, crate::estimate::Entry>,
    tag: &str,
    issues: &mut Vec<String>,
) {
    for kk in KesKey::ALL {
        let (key, unit) = (kk.as_str(), kk.unit());
        let k = if key.starts_with(|c: char| c.is_ascii_digit()) {
            format!("{key:?}")
        } else {
            key.to_string()
        };
        let Some(e) = params.get(key) else {
            issues.push(format!("{tag}: {key}: no value after the estimation rules"));
            continue;
        };
        let vals = if e.directional {
            format!("warp = {:?}, weft = {:?}", e.warp, e.weft)
        } else {
            format!("value = {:?}", e.warp)
        };
        let mut extra = String::new();
        if let Some(r) = &e.rule {
            extra.push_str(&format!(", rule = {r:?}"));
        }
        if let Some(s) = &e.source {
            extra.push_str(&format!(", source = {s:?}"));
        }
        t.push_str(&format!(
            "{k} = {{ {vals}, unit = {unit:?}, provenance = {:?}{extra} }}\n",
            e.provenance
        ));
    }
}

/// The values a row's cells give, by parameter (a pair with one half empty filled from
/// the other with `estimate`, by estimation rule 0), the empty columns, and whether a
/// cell is not a number (each such cell an issue of the row `tag`).
#[allow(clippy::type_complexity)]
fn read_cells(
    cell: &dyn Fn(&str) -> String,
    col: &dyn Fn(&str) -> Option<usize>,
    tag: &str,
    src: &str,
    estimate: bool,
    issues: &mut Vec<String>,
) -> (
    BTreeMap<&'static str, crate::estimate::Entry>,
    Vec<String>,
    bool,
) {
    let mut bad = false;
    // The cell of a column: None when empty, an issue when not a number.
    let mut number = |h: &str, issues: &mut Vec<String>| -> Option<f64> {
        let c = cell(h);
        if c.is_empty() {
            return None;
        }
        match c.parse::<f64>() {
            Ok(x) if x.is_finite() => Some(x),
            _ => {
                issues.push(format!("{tag}: column '{h}': not a number (value {c:?})"));
                bad = true;
                None
            }
        }
    };
    let mut params: BTreeMap<&'static str, crate::estimate::Entry> = BTreeMap::new();
    let mut empty = Vec::new();
    for kk in KesKey::ALL {
        let (key, shape) = (kk.as_str(), kk.shape());
        let split = shape == Shape::Directional || (shape == Shape::Surface && col(key).is_none());
        let measured = |w: f64, f: f64| crate::estimate::Entry {
            warp: w,
            weft: f,
            directional: split,
            provenance: "measured",
            rule: None,
            source: Some(src.to_string()),
        };
        if split {
            let (cw, cf) = (format!("{key}_warp"), format!("{key}_weft"));
            match (number(&cw, issues), number(&cf, issues)) {
                (Some(w), Some(f)) => {
                    params.insert(key, measured(w, f));
                }
                (None, None) => empty.extend([cw, cf]),
                (one_w, one_f) => {
                    // Half of a pair (estimation rule 0).
                    let (have, miss, v) = match (one_w, one_f) {
                        (Some(v), _) => (&cw, &cf, v),
                        (_, Some(v)) => (&cf, &cw, v),
                        _ => unreachable!("one of the pair is given"),
                    };
                    if estimate {
                        params.insert(
                            key,
                            crate::estimate::Entry {
                                provenance: "estimated",
                                rule: Some(format!(
                                    "{have} measured ({v:?}); {miss} missing in the CSV, taken equal to it"
                                )),
                                ..measured(v, v)
                            },
                        );
                    } else {
                        empty.push(miss.clone());
                    }
                }
            }
        } else {
            match number(key, issues) {
                Some(v) => {
                    params.insert(key, measured(v, v));
                }
                None => empty.push(key.to_string()),
            }
        }
    }
    (params, empty, bad)
}
