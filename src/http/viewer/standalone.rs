//! The viewer as one self-contained `index.html` for file mode without a
//! server (`weldpath viewer --out FILE`). Chromium refuses module scripts
//! from `file://`, so every module is inlined as a `data:` URL behind an
//! import map, its relative imports rewritten to the map's `@weldpath/` names,
//! and the style sheet is inlined too.

use base64::Engine;
use base64::engine::general_purpose::STANDARD;

use super::assets::{ASSETS, asset, imports, resolve};

/// The import map's prefix for the viewer's modules.
const PREFIX: &str = "@weldpath/";
/// The page's style sheet link, replaced by the sheet itself.
const STYLE_LINK: &str = r#"<link rel="stylesheet" href="/viewer/viewer.css" />"#;
/// The page's entry script, replaced by the import map and an inline entry.
const ENTRY: &str = r#"<script type="module" src="/viewer/main.js"></script>"#;

/// Why the page could not be assembled: the asset table and the page disagree.
#[derive(Debug, thiserror::Error)]
pub enum StandaloneError {
    /// The page lacks a tag that is replaced.
    #[error("index.html has no {0}")]
    MissingTag(&'static str),
    /// A module imports something that is not a relative path in the table.
    #[error("{module}: cannot inline the import {specifier:?}")]
    Import {
        /// The importing module.
        module: &'static str,
        /// The specifier.
        specifier: String,
    },
}

/// A module's source with each relative import replaced by its `@weldpath/` name.
fn rewrite(path: &'static str, source: &str) -> Result<String, StandaloneError> {
    let found = imports(source).map_err(|e| StandaloneError::Import { module: path, specifier: e })?;
    let mut out = source.to_string();
    // From the end, so the earlier ranges stay valid.
    for import in found.iter().rev() {
        let target = resolve(path, import.specifier)
            .filter(|t| asset(t).is_some())
            .ok_or_else(|| StandaloneError::Import { module: path, specifier: import.specifier.to_string() })?;
        out.replace_range(import.at.clone(), &format!("{PREFIX}{target}"));
    }
    Ok(out)
}

/// The self-contained page.
pub fn standalone_html() -> Result<String, StandaloneError> {
    let page = asset("index.html").map(|a| a.text()).ok_or(StandaloneError::MissingTag("page"))?;
    let css = asset("viewer.css").map(|a| a.text()).ok_or(StandaloneError::MissingTag("style sheet"))?;
    if !page.contains(STYLE_LINK) {
        return Err(StandaloneError::MissingTag("style sheet link"));
    }
    if !page.contains(ENTRY) {
        return Err(StandaloneError::MissingTag("module entry script"));
    }
    let mut map = serde_json::Map::new();
    for a in ASSETS.iter().filter(|a| a.path.ends_with(".js")) {
        let source = rewrite(a.path, a.text())?;
        let url = format!("data:text/javascript;base64,{}", STANDARD.encode(source));
        map.insert(format!("{PREFIX}{}", a.path), serde_json::Value::String(url));
    }
    let import_map = serde_json::json!({ "imports": map });
    // `</` never occurs in the JSON of base64 strings and ids, so the map cannot close its tag early.
    let entry = format!(
        "<script type=\"importmap\">{import_map}</script>\n    <script type=\"module\">import '{PREFIX}main.js';</script>"
    );
    Ok(page
        .replacen("<html lang=\"en\">", "<html lang=\"en\" data-standalone=\"\">", 1)
        .replacen(STYLE_LINK, &format!("<style>\n{css}</style>"), 1)
        .replacen(ENTRY, &entry, 1))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_module_is_inlined_with_rewritten_imports() {
        let html = standalone_html().unwrap();
        assert!(html.contains("data-standalone"));
        assert!(!html.contains("src=\"/viewer/"), "no server paths are left");
        assert!(!html.contains("href=\"/viewer/viewer.css\""));
        let start = html.find("<script type=\"importmap\">").unwrap() + "<script type=\"importmap\">".len();
        let end = start + html[start..].find("</script>").unwrap();
        let map: serde_json::Value = serde_json::from_str(&html[start..end]).unwrap();
        let imports = map["imports"].as_object().unwrap();
        assert_eq!(imports.len(), ASSETS.iter().filter(|a| a.path.ends_with(".js")).count());
        for (name, url) in imports {
            let b64 = url.as_str().unwrap().strip_prefix("data:text/javascript;base64,").unwrap();
            let source = String::from_utf8(STANDARD.decode(b64).unwrap()).unwrap();
            for import in super::imports(&source).unwrap() {
                let spec = import.specifier;
                assert!(spec.starts_with(PREFIX), "{name} still imports {spec}");
                assert!(imports.contains_key(spec), "{name} imports {spec}, which is not in the map");
            }
        }
    }

    #[test]
    fn imports_over_several_lines_are_rewritten() {
        let out =
            rewrite("views/x.js", "import {\n  a,\n  b,\n} from '../constants.js';\nimport './gantt.js';\n").unwrap();
        assert_eq!(out, "import {\n  a,\n  b,\n} from '@weldpath/constants.js';\nimport '@weldpath/views/gantt.js';\n");
    }

    #[test]
    fn a_non_relative_import_is_refused() {
        let err = rewrite("main.js", "import { x } from 'https://cdn.example/x.js';\n").unwrap_err();
        assert!(err.to_string().contains("cdn.example"), "{err}");
    }
}
