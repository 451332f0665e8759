//! The viewer's static asset table: every file the browser may load, embedded
//! with `include_bytes!`, with its content type and a content-hash ETag.

use std::sync::LazyLock;

use sha2::{Digest, Sha256};

/// One embedded file.
#[derive(Debug)]
pub struct Asset {
    /// Path below `/viewer/`.
    pub path: &'static str,
    /// `Content-Type`.
    pub content_type: &'static str,
    /// The file.
    pub body: &'static [u8],
}

/// `text/javascript`, which browsers require of module scripts.
const JS: &str = "text/javascript; charset=utf-8";
/// Style sheets.
const CSS: &str = "text/css; charset=utf-8";
/// The page.
const HTML: &str = "text/html; charset=utf-8";

/// Builds the table from paths relative to `src/http/viewer/`.
macro_rules! assets {
    ($($path:literal => $kind:expr),* $(,)?) => {
        &[$(Asset { path: $path, content_type: $kind, body: include_bytes!($path) }),*]
    };
}

/// Every asset of the viewer. A test checks that it lists every file of the
/// folder and that every module import resolves to an entry.
pub static ASSETS: &[Asset] = assets![
    "index.html" => HTML,
    "viewer.css" => CSS,
    "main.js" => JS,
    "app-state.js" => JS,
    "constants.js" => JS,
    "hooks.js" => JS,
    "router.js" => JS,
    "api/auth.js" => JS,
    "api/client.js" => JS,
    "api/sse.js" => JS,
    "charts/axes.js" => JS,
    "charts/convergence.js" => JS,
    "charts/heatmap.js" => JS,
    "charts/pareto.js" => JS,
    "model/plan.js" => JS,
    "model/robot-state.js" => JS,
    "model/trace-model.js" => JS,
    "pages/compare.js" => JS,
    "pages/file.js" => JS,
    "pages/job.js" => JS,
    "pages/jobs.js" => JS,
    "pages/play.js" => JS,
    "pages/sheet.js" => JS,
    "pages/source.js" => JS,
    "util/dom.js" => JS,
    "util/num.js" => JS,
    "util/sleep.js" => JS,
    "views/events.js" => JS,
    "views/gantt.js" => JS,
    "views/gap-panel.js" => JS,
    "views/help.js" => JS,
    "views/job-result.js" => JS,
    "views/player.js" => JS,
    "views/quality.js" => JS,
    "views/robot-panel.js" => JS,
    "views/side-panel.js" => JS,
    "views/table.js" => JS,
    "views/widgets.js" => JS,
];

/// The ETag of each asset, in table order: `"` + 16 bytes of its SHA-256 in hex + `"`.
static ETAGS: LazyLock<Vec<String>> = LazyLock::new(|| {
    ASSETS
        .iter()
        .map(|a| {
            let digest = Sha256::digest(a.body);
            let hex: String = digest[..16].iter().map(|b| format!("{b:02x}")).collect();
            format!("\"{hex}\"")
        })
        .collect()
});

impl Asset {
    /// The content-hash entity tag, quoted.
    pub fn etag(&self) -> &'static str {
        let i = ASSETS.iter().position(|a| std::ptr::eq(a, self)).unwrap_or(0);
        ETAGS.get(i).map(String::as_str).unwrap_or("\"\"")
    }

    /// The body as text (every asset is UTF-8).
    pub fn text(&self) -> &'static str {
        std::str::from_utf8(self.body).unwrap_or("")
    }
}

/// The asset at `path` (below `/viewer/`), if any.
pub fn asset(path: &str) -> Option<&'static Asset> {
    ASSETS.iter().find(|a| a.path == path)
}

/// The module specifiers a JS module imports: the quoted string after `from`
/// or a bare `import` at the start of a line.
pub fn imports(source: &str) -> Vec<&str> {
    source
        .lines()
        .filter(|l| l.starts_with("import ") || (l.starts_with("export ") && l.contains(" from ")))
        .filter_map(|l| {
            let rest = l.rsplit_once(" from ").map_or_else(|| l.strip_prefix("import ").unwrap_or(l), |(_, r)| r);
            let rest = rest.trim_start();
            let quote = rest.chars().next().filter(|c| *c == '\'' || *c == '"')?;
            rest[1..].split(quote).next()
        })
        .collect()
}

/// Resolves a relative specifier (`./x.js`, `../a/b.js`) against the asset
/// path of the importing module; `None` for anything else.
pub fn resolve(from: &str, specifier: &str) -> Option<String> {
    if !(specifier.starts_with("./") || specifier.starts_with("../")) {
        return None;
    }
    let mut parts: Vec<&str> = from.split('/').collect();
    parts.pop();
    for seg in specifier.split('/') {
        match seg {
            "." => {}
            ".." => {
                parts.pop()?;
            }
            s => parts.push(s),
        }
    }
    Some(parts.join("/"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::{BTreeSet, HashSet};
    use std::path::Path;

    fn files(dir: &Path, base: &Path, out: &mut BTreeSet<String>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                files(&p, base, out);
            } else if p.extension().is_some_and(|x| x != "rs") {
                out.insert(p.strip_prefix(base).unwrap().to_string_lossy().replace('\\', "/"));
            }
        }
    }

    #[test]
    fn the_table_lists_every_file_of_the_folder_once() {
        let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/http/viewer");
        let mut on_disk = BTreeSet::new();
        files(&base, &base, &mut on_disk);
        let listed: BTreeSet<String> = ASSETS.iter().map(|a| a.path.to_string()).collect();
        assert_eq!(listed.len(), ASSETS.len(), "a path is listed twice");
        assert_eq!(listed, on_disk);
    }

    #[test]
    fn every_import_resolves_to_an_asset_and_every_module_is_reachable() {
        let mut seen = HashSet::new();
        let mut todo = vec!["main.js".to_string()];
        while let Some(path) = todo.pop() {
            if !seen.insert(path.clone()) {
                continue;
            }
            let a = asset(&path).unwrap_or_else(|| panic!("{path} is imported but not in the table"));
            for spec in imports(a.text()) {
                let target = resolve(&path, spec).unwrap_or_else(|| panic!("{path}: {spec} is not relative"));
                todo.push(target);
            }
        }
        for a in ASSETS.iter().filter(|a| a.path.ends_with(".js")) {
            assert!(seen.contains(a.path), "{} is never imported", a.path);
            assert_eq!(a.content_type, JS);
            assert!(a.text().starts_with("// @ts-check"), "{} is not type-checked", a.path);
        }
    }

    #[test]
    fn etags_follow_the_content() {
        let tags: HashSet<&str> = ASSETS.iter().map(Asset::etag).collect();
        assert_eq!(tags.len(), ASSETS.len());
        let tag = asset("main.js").unwrap().etag();
        assert_eq!(tag.len(), 34);
        assert!(tag.starts_with('"') && tag.ends_with('"'));
    }

    #[test]
    fn imports_and_resolution() {
        let src = "// @ts-check\nimport { a } from './x.js';\nimport './side.js';\nexport { b } from \"../y.js\";\n  import('no')\n";
        assert_eq!(imports(src), vec!["./x.js", "./side.js", "../y.js"]);
        assert_eq!(resolve("pages/job.js", "../api/client.js").as_deref(), Some("api/client.js"));
        assert_eq!(resolve("main.js", "./util/dom.js").as_deref(), Some("util/dom.js"));
        assert_eq!(resolve("main.js", "../x.js"), None);
        assert_eq!(resolve("main.js", "x.js"), None);
    }
}
