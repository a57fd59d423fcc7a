//! The fabric library: KES-F parameter files (`haptex-fabric/1`, see `fabrics/FORMAT.md`),
//! loaded and validated, with provenance for every value.
//!
//! The shipped fabrics are embedded in the binary; a lab adds its own by path or by
//! dropping files into a user folder (`$HAPTEX_FABRICS`, else `~/.haptex/fabrics`). Every
//! problem is reported as `<file>: <key path>: <what is wrong, with the value>`.

use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Where a value comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Provenance {
    /// Copied from the cited source.
    Measured,
    /// A documented transformation of measured numbers.
    Converted,
    /// Not determined by a measurement of this fabric.
    Estimated,
}

/// Fabric construction class.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Kind {
    /// Woven.
    Woven,
    /// Denim.
    Denim,
    /// Knit.
    Knit,
    /// Nonwoven.
    Nonwoven,
    /// Unknown or mixed.
    Other,
}

impl Kind {
    fn parse(s: &str) -> Option<Kind> {
        Some(match s {
            "woven" => Kind::Woven,
            "denim" => Kind::Denim,
            "knit" => Kind::Knit,
            "nonwoven" => Kind::Nonwoven,
            "other" => Kind::Other,
            _ => return None,
        })
    }

    /// Name as in the files.
    pub fn as_str(&self) -> &'static str {
        match self {
            Kind::Woven => "woven",
            Kind::Denim => "denim",
            Kind::Knit => "knit",
            Kind::Nonwoven => "nonwoven",
            Kind::Other => "other",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Shape {
    Directional,
    Scalar,
    Surface,
}

/// The 18 parameters: key, unit string, shape, plausible range (inclusive).
const SPEC: [(&str, &str, Shape, f64, f64); 18] = [
    ("W", "mg/cm2", Shape::Scalar, 1.0, 100.0),
    ("T0", "mm", Shape::Scalar, 0.05, 10.0),
    ("TM", "mm", Shape::Scalar, 0.02, 10.0),
    ("LT", "-", Shape::Directional, 0.3, 1.2),
    ("WT", "gf.cm/cm2", Shape::Directional, 0.1, 600.0),
    ("RT", "%", Shape::Directional, 10.0, 100.0),
    ("EMT", "%", Shape::Directional, 0.5, 200.0),
    ("B", "gf.cm2/cm", Shape::Directional, 0.001, 5.0),
    ("2HB", "gf.cm/cm", Shape::Directional, 0.0005, 5.0),
    ("G", "gf/cm.deg", Shape::Directional, 0.05, 20.0),
    ("2HG", "gf/cm", Shape::Directional, 0.01, 30.0),
    ("2HG5", "gf/cm", Shape::Directional, 0.02, 40.0),
    ("LC", "-", Shape::Scalar, 0.05, 1.2),
    ("WC", "gf.cm/cm2", Shape::Scalar, 0.005, 5.0),
    ("RC", "%", Shape::Scalar, 10.0, 100.0),
    ("MIU", "-", Shape::Surface, 0.05, 1.0),
    ("MMD", "-", Shape::Surface, 0.001, 0.2),
    ("SMD", "um", Shape::Surface, 0.2, 50.0),
];

/// Parameter keys in file order.
pub fn parameter_keys() -> impl Iterator<Item = &'static str> {
    SPEC.iter().map(|s| s.0)
}

/// Unit string of a parameter.
pub fn unit_of(key: &str) -> &'static str {
    SPEC.iter().find(|s| s.0 == key).map_or("", |s| s.1)
}

/// One parameter of one fabric.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct KesValue {
    /// Warp value (the value itself for scalars).
    pub warp: f64,
    /// Weft value (equal to warp for scalars).
    pub weft: f64,
    /// True for warp/weft pairs.
    pub directional: bool,
    /// Provenance.
    pub provenance: Provenance,
    /// The rule for converted/estimated values.
    pub rule: Option<String>,
    /// Where a measured value comes from, when not the citation.
    pub source: Option<String>,
}

/// A validated fabric.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Fabric {
    /// Name (file stem).
    pub name: String,
    /// Construction class.
    pub kind: Kind,
    /// Description.
    pub description: String,
    /// Citation of the source.
    pub citation: String,
    /// Licence of the source.
    pub license: String,
    /// Notes.
    pub notes: Option<String>,
    /// Where it was loaded from (`embedded:<name>.toml` or a path).
    pub origin: String,
    /// The 18 KES-F parameters by key.
    pub params: BTreeMap<String, KesValue>,
}

impl Fabric {
    /// A parameter (always present in a validated fabric).
    pub fn get(&self, key: &str) -> &KesValue {
        static MISSING: KesValue = KesValue {
            warp: f64::NAN,
            weft: f64::NAN,
            directional: false,
            provenance: Provenance::Estimated,
            rule: None,
            source: None,
        };
        self.params.get(key).unwrap_or(&MISSING)
    }

    /// Warp value of a parameter.
    pub fn warp(&self, key: &str) -> f64 {
        self.get(key).warp
    }

    /// Weft value of a parameter.
    pub fn weft(&self, key: &str) -> f64 {
        self.get(key).weft
    }

    /// Scalar value of a parameter.
    pub fn value(&self, key: &str) -> f64 {
        self.get(key).warp
    }

    /// Weight per area, g/m² (for listing).
    pub fn weight_g_m2(&self) -> f64 {
        self.value("W") * 10.0
    }

    /// Short source (first clause of the citation).
    pub fn short_source(&self) -> String {
        let s = self.citation.split(['"', ',']).next().unwrap_or("").trim();
        if s.is_empty() {
            self.citation.chars().take(60).collect()
        } else {
            s.to_string()
        }
    }
}

/// Problems with fabric files.
#[derive(Debug, Error)]
pub enum FabricError {
    /// The file cannot be read.
    #[error("{file}: cannot read: {error}")]
    Io {
        /// File.
        file: String,
        /// Why.
        error: String,
    },
    /// Validation failed; one line per problem.
    #[error("{}", issues.join("\n"))]
    Invalid {
        /// `<file>: <key path>: <what>` lines.
        issues: Vec<String>,
    },
    /// No fabric of that name.
    #[error("no fabric named {name:?}; known: {known}")]
    Unknown {
        /// The name asked for.
        name: String,
        /// Known names.
        known: String,
    },
}

fn name_ok(s: &str) -> bool {
    !s.is_empty()
        && s.split('-').all(|p| {
            !p.is_empty()
                && p.chars()
                    .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit())
        })
}

fn num(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Float(f) => Some(*f),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

/// Parse and validate one fabric file's text. `file` names it in messages, `stem` is the
/// expected name (the file stem), `origin` is recorded.
pub fn parse_fabric(
    text: &str,
    file: &str,
    stem: &str,
    origin: &str,
) -> Result<Fabric, FabricError> {
    let table: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| FabricError::Invalid {
            issues: vec![format!(
                "{file}: TOML: {}",
                e.to_string().trim().replace('\n', " ")
            )],
        })?;
    let mut issues = Vec::new();
    let mut err = |path: &str, what: String| issues.push(format!("{file}: {path}: {what}"));
    for k in table.keys() {
        if !["format", "name", "kind", "description", "source", "params"].contains(&k.as_str()) {
            err(k, format!("unknown key (value '{}')", table[k]));
        }
    }
    let text_key = |k: &str, err: &mut dyn FnMut(&str, String)| -> String {
        match table.get(k) {
            Some(toml::Value::String(s)) if !s.trim().is_empty() => s.clone(),
            Some(v) => {
                err(k, format!("must be a non-empty string (value {v})"));
                String::new()
            }
            None => {
                err(k, "missing".into());
                String::new()
            }
        }
    };
    let format = text_key("format", &mut err);
    if !format.is_empty() && format != "haptex-fabric/1" {
        err(
            "format",
            format!("must be \"haptex-fabric/1\" (value {format:?})"),
        );
    }
    let name = text_key("name", &mut err);
    if !name.is_empty() && (!name_ok(&name) || name != stem) {
        err(
            "name",
            format!(
                "must be lowercase-hyphenated and equal the file stem {stem:?} (value {name:?})"
            ),
        );
    }
    let kind_s = text_key("kind", &mut err);
    let kind = Kind::parse(&kind_s);
    if kind.is_none() && !kind_s.is_empty() {
        err(
            "kind",
            format!("must be one of woven, denim, knit, nonwoven, other (value {kind_s:?})"),
        );
    }
    let description = text_key("description", &mut err);
    let (mut citation, mut license, mut notes) = (String::new(), String::new(), None);
    match table.get("source") {
        Some(toml::Value::Table(src)) => {
            for (k, v) in src {
                match (k.as_str(), v) {
                    ("citation", toml::Value::String(s)) if !s.trim().is_empty() => {
                        citation = s.clone()
                    }
                    ("license", toml::Value::String(s)) if !s.trim().is_empty() => {
                        license = s.clone()
                    }
                    ("notes", toml::Value::String(s)) => notes = Some(s.clone()),
                    ("citation" | "license" | "notes", v) => err(
                        &format!("source.{k}"),
                        format!("must be a non-empty string (value {v})"),
                    ),
                    (k, v) => err(&format!("source.{k}"), format!("unknown key (value {v})")),
                }
            }
            if citation.is_empty() && !src.contains_key("citation") {
                err("source.citation", "missing".into());
            }
            if license.is_empty() && !src.contains_key("license") {
                err("source.license", "missing".into());
            }
        }
        _ => err("source", "missing table".into()),
    }
    let mut params = BTreeMap::new();
    match table.get("params") {
        Some(toml::Value::Table(pt)) => {
            for k in pt.keys() {
                if !SPEC.iter().any(|s| s.0 == k) {
                    err(
                        &format!("params.{k}"),
                        format!("unknown parameter (value {})", pt[k]),
                    );
                }
            }
            for &(key, unit, shape, lo, hi) in &SPEC {
                let path = format!("params.{key}");
                let Some(entry) = pt.get(key) else {
                    err(&path, "missing parameter".into());
                    continue;
                };
                let Some(e) = entry.as_table() else {
                    err(&path, format!("must be an inline table (value {entry})"));
                    continue;
                };
                for k in e.keys() {
                    if ![
                        "value",
                        "warp",
                        "weft",
                        "unit",
                        "provenance",
                        "rule",
                        "source",
                    ]
                    .contains(&k.as_str())
                    {
                        err(
                            &format!("{path}.{k}"),
                            format!("unknown key (value {})", e[k]),
                        );
                    }
                }
                match e.get("unit").and_then(|u| u.as_str()) {
                    Some(u) if u == unit => {}
                    Some(u) => err(
                        &format!("{path}.unit"),
                        format!("must be {unit:?} (value {u:?})"),
                    ),
                    None => err(
                        &format!("{path}.unit"),
                        format!("missing (must be {unit:?})"),
                    ),
                }
                let prov = match e.get("provenance").and_then(|p| p.as_str()) {
                    Some("measured") => Some(Provenance::Measured),
                    Some("converted") => Some(Provenance::Converted),
                    Some("estimated") => Some(Provenance::Estimated),
                    Some(p) => {
                        err(
                            &format!("{path}.provenance"),
                            format!("must be measured, converted or estimated (value {p:?})"),
                        );
                        None
                    }
                    None => {
                        err(&format!("{path}.provenance"), "missing".into());
                        None
                    }
                };
                let rule = e.get("rule").and_then(|r| r.as_str()).map(str::to_string);
                match (prov, &rule) {
                    (Some(Provenance::Measured), Some(_)) => err(
                        &format!("{path}.rule"),
                        "not allowed for a measured value (mark it converted)".into(),
                    ),
                    (Some(Provenance::Converted | Provenance::Estimated), None) => err(
                        &format!("{path}.rule"),
                        "required for converted and estimated values".into(),
                    ),
                    (_, Some(r)) if r.trim().is_empty() => {
                        err(&format!("{path}.rule"), "must not be empty".into())
                    }
                    _ => {}
                }
                let source = e.get("source").and_then(|r| r.as_str()).map(str::to_string);
                let has_value = e.contains_key("value");
                let has_pair = e.contains_key("warp") || e.contains_key("weft");
                let shape_ok = match shape {
                    Shape::Directional => {
                        !has_value && e.contains_key("warp") && e.contains_key("weft")
                    }
                    Shape::Scalar => has_value && !has_pair,
                    Shape::Surface => {
                        has_value != has_pair
                            && (has_value || (e.contains_key("warp") && e.contains_key("weft")))
                    }
                };
                if !shape_ok {
                    let want = match shape {
                        Shape::Directional => "warp and weft (no value)",
                        Shape::Scalar => "value (no warp/weft)",
                        Shape::Surface => "either value or both warp and weft",
                    };
                    err(&path, format!("needs {want}"));
                    continue;
                }
                let mut get = |k: &str| -> f64 {
                    let Some(v) = e.get(k) else { return f64::NAN };
                    match num(v) {
                        Some(x) if x.is_finite() => {
                            if x < lo || x > hi {
                                err(
                                    &format!("{path}.{k}"),
                                    format!(
                                        "value {x} {unit} outside the plausible range {lo}-{hi} {unit}"
                                    ),
                                );
                            }
                            x
                        }
                        _ => {
                            err(
                                &format!("{path}.{k}"),
                                format!("must be a finite number (value {v})"),
                            );
                            f64::NAN
                        }
                    }
                };
                let (w, f, directional) = if has_value {
                    let v = get("value");
                    (v, v, false)
                } else {
                    (get("warp"), get("weft"), true)
                };
                if let Some(p) = prov {
                    params.insert(
                        key.to_string(),
                        KesValue {
                            warp: w,
                            weft: f,
                            directional,
                            provenance: p,
                            rule,
                            source,
                        },
                    );
                }
            }
        }
        _ => err("params", "missing table".into()),
    }
    // Cross-checks.
    let g = |k: &str| params.get(k).map(|v: &KesValue| (v.warp, v.weft));
    if let (Some((t0, _)), Some((tm, _))) = (g("T0"), g("TM"))
        && tm >= t0
    {
        err(
            "params.TM",
            format!("value {tm} mm must be below T0 = {t0} mm"),
        );
    }
    if let (Some(lt), Some(wt), Some(emt)) = (g("LT"), g("WT"), g("EMT")) {
        for (dir, l, w, e) in [("warp", lt.0, wt.0, emt.0), ("weft", lt.1, wt.1, emt.1)] {
            let want = l * 500.0 * (e / 100.0) / 2.0;
            if (w - want).abs() > 0.05 * want {
                err(
                    &format!("params.WT.{dir}"),
                    format!(
                        "value {w} gf.cm/cm2 differs by more than 5 % from LT x 500 x EMT/200 = {want:.4}"
                    ),
                );
            }
        }
    }
    if let (Some((lc, _)), Some((wc, _)), Some((t0, _)), Some((tm, _))) =
        (g("LC"), g("WC"), g("T0"), g("TM"))
    {
        let want = lc * 50.0 * (t0 - tm) / 10.0 / 2.0;
        if (wc - want).abs() > 0.05 * want.abs() {
            err(
                "params.WC",
                format!(
                    "value {wc} gf.cm/cm2 differs by more than 5 % from LC x 50 x (T0-TM)/20 = {want:.4}"
                ),
            );
        }
    }
    if let (Some(h), Some(h5)) = (g("2HG"), g("2HG5")) {
        for (dir, a, b) in [("warp", h.0, h5.0), ("weft", h.1, h5.1)] {
            if a > b {
                err(
                    &format!("params.2HG.{dir}"),
                    format!("value {a} gf/cm must not exceed 2HG5 = {b} gf/cm"),
                );
            }
        }
    }
    if !issues.is_empty() {
        return Err(FabricError::Invalid { issues });
    }
    Ok(Fabric {
        name,
        kind: kind.unwrap_or(Kind::Other),
        description,
        citation,
        license,
        notes,
        origin: origin.to_string(),
        params,
    })
}

/// Load a fabric file from disk.
pub fn load_file(path: &Path) -> Result<Fabric, FabricError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| FabricError::Io {
        file: file.clone(),
        error: e.to_string(),
    })?;
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("");
    parse_fabric(&text, &file, stem, &file)
}

macro_rules! embedded {
    ($($name:literal),* $(,)?) => {
        &[$(($name, include_str!(concat!("../fabrics/", $name, ".toml")))),*]
    };
}

/// The shipped fabric files.
pub const EMBEDDED: &[(&str, &str)] = embedded!(
    "11oz-black-denim",
    "camel-ponte-roma",
    "gray-interlock",
    "ivory-rib-knit",
    "kumari2016-denim-a",
    "kumari2016-denim-b",
    "kumari2016-denim-c",
    "kumari2016-denim-d",
    "kumari2016-denim-e",
    "kumari2016-denim-f",
    "navy-sparkle-sweat",
    "pink-ribbon-brown",
    "royal-target",
    "tango-red-jet-set",
    "white-dots-on-blk",
    "white-swim-solid",
);

/// The user fabric folder: `$HAPTEX_FABRICS`, else `~/.haptex/fabrics`.
pub fn user_dir() -> Option<PathBuf> {
    if let Some(d) = std::env::var_os("HAPTEX_FABRICS") {
        return Some(PathBuf::from(d));
    }
    std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".haptex").join("fabrics"))
}

/// The library: shipped fabrics plus the user folder's (a user file overrides a shipped
/// one of the same name).
#[derive(Clone, Debug)]
pub struct Library {
    /// Fabrics by name.
    pub fabrics: BTreeMap<String, Fabric>,
}

impl Library {
    /// Only the shipped fabrics.
    pub fn embedded() -> Result<Library, FabricError> {
        let mut fabrics = BTreeMap::new();
        let mut issues = Vec::new();
        for (name, text) in EMBEDDED {
            match parse_fabric(
                text,
                &format!("{name}.toml"),
                name,
                &format!("embedded:{name}.toml"),
            ) {
                Ok(f) => {
                    fabrics.insert(f.name.clone(), f);
                }
                Err(FabricError::Invalid { issues: i }) => issues.extend(i),
                Err(e) => issues.push(e.to_string()),
            }
        }
        if issues.is_empty() {
            Ok(Library { fabrics })
        } else {
            Err(FabricError::Invalid { issues })
        }
    }

    /// Shipped fabrics plus every `*.toml` in `dir` (if it exists).
    pub fn with_dir(dir: Option<&Path>) -> Result<Library, FabricError> {
        let mut lib = Library::embedded()?;
        let Some(dir) = dir else { return Ok(lib) };
        let Ok(rd) = std::fs::read_dir(dir) else {
            return Ok(lib);
        };
        let mut paths: Vec<PathBuf> = rd
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "toml"))
            .collect();
        paths.sort();
        let mut issues = Vec::new();
        for p in paths {
            match load_file(&p) {
                Ok(f) => {
                    lib.fabrics.insert(f.name.clone(), f);
                }
                Err(FabricError::Invalid { issues: i }) => issues.extend(i),
                Err(e) => issues.push(e.to_string()),
            }
        }
        if issues.is_empty() {
            Ok(lib)
        } else {
            Err(FabricError::Invalid { issues })
        }
    }

    /// A fabric by name, or by path when the argument names a `.toml` file.
    pub fn get(&self, name_or_path: &str) -> Result<Fabric, FabricError> {
        if name_or_path.ends_with(".toml") || name_or_path.contains('/') {
            return load_file(Path::new(name_or_path));
        }
        self.fabrics
            .get(name_or_path)
            .cloned()
            .ok_or_else(|| FabricError::Unknown {
                name: name_or_path.to_string(),
                known: self.fabrics.keys().cloned().collect::<Vec<_>>().join(", "),
            })
    }
}

/// Columns of the CSV import.
const CSV_SCALARS: [&str; 7] = ["W", "T0", "TM", "LC", "WC", "RC", "name"];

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
    let headers = rdr
        .headers()
        .map_err(|e| FabricError::Invalid {
            issues: vec![format!("{file}: header: {e}")],
        })?
        .clone();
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
            || SPEC.iter().any(|s| {
                s.2 != Shape::Scalar
                    && (h == format!("{}_warp", s.0) || h == format!("{}_weft", s.0))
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
    for s in SPEC.iter().filter(|s| s.2 == Shape::Directional) {
        required.push(format!("{}_warp", s.0));
        required.push(format!("{}_weft", s.0));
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
    if !issues.is_empty() {
        return Err(FabricError::Invalid { issues });
    }
    let mut out = Vec::new();
    let mut names = std::collections::BTreeSet::new();
    for (ri, rec) in rdr.records().enumerate() {
        let row = ri + 2;
        let rec = match rec {
            Ok(r) => r,
            Err(e) => {
                issues.push(format!("{file}: row {row}: {e}"));
                continue;
            }
        };
        if rec.iter().all(|c| c.is_empty()) {
            continue;
        }
        let cell = |h: &str| col(h).and_then(|i| rec.get(i)).unwrap_or("").to_string();
        let name = cell("name");
        let tag = format!("{file}: row {row} ({name})");
        if !name_ok(&name) || !names.insert(name.clone()) {
            issues.push(format!(
                "{tag}: column 'name': must be lowercase-hyphenated and unique (value {name:?})"
            ));
            continue;
        }
        let cit = {
            let c = cell("citation");
            if c.is_empty() {
                citation.unwrap_or("").to_string()
            } else {
                c
            }
        };
        let lic = {
            let c = cell("license");
            if c.is_empty() {
                license.unwrap_or("").to_string()
            } else {
                c
            }
        };
        if cit.is_empty() || lic.is_empty() {
            issues.push(format!(
                "{tag}: no citation or license (give the columns or --citation/--license)"
            ));
            continue;
        }
        let mut t = String::new();
        t.push_str(
            "# Imported from a CSV of KES-F values by `haptex fabric import`; see FORMAT.md.\n",
        );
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
        let src = format!("{file}, row {row}");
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
        for &(key, _, shape, _, _) in &SPEC {
            let split =
                shape == Shape::Directional || (shape == Shape::Surface && col(key).is_none());
            let measured = |w: f64, f: f64| crate::estimate::Entry {
                warp: w,
                weft: f,
                directional: split,
                provenance: "measured",
                rule: None,
                source: Some(src.clone()),
            };
            if split {
                let (cw, cf) = (format!("{key}_warp"), format!("{key}_weft"));
                match (number(&cw, &mut issues), number(&cf, &mut issues)) {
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
                match number(key, &mut issues) {
                    Some(v) => {
                        params.insert(key, measured(v, v));
                    }
                    None => empty.push(key.to_string()),
                }
            }
        }
        if !estimate && !empty.is_empty() {
            for h in &empty {
                if cell(h).is_empty() {
                    issues.push(format!(
                        "{tag}: column '{h}': empty; fill it or use --estimate"
                    ));
                }
            }
            continue;
        }
        if bad {
            continue;
        }
        if estimate && let Err(e) = crate::estimate::fill(&mut params, &cell("kind")) {
            issues.push(format!("{tag}: {e}"));
            continue;
        }
        for &(key, unit, _, _, _) in &SPEC {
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
        match parse_fabric(&t, &format!("{file}: row {row} ({name})"), &name, "import") {
            Ok(_) => out.push((name, t)),
            Err(FabricError::Invalid { issues: i }) => issues.extend(i),
            Err(e) => issues.push(e.to_string()),
        }
    }
    if issues.is_empty() {
        Ok(out)
    } else {
        Err(FabricError::Invalid { issues })
    }
}
