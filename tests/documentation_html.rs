//! Each archive's `documentation/index.html` as a browser shows it: Chromium (Debian's
//! `chromium-headless-shell`, headless) lays the page out, and a probe measures it: the
//! equations are MathML that the browser lays out as mathematics (every `math` element has a
//! size and fits the page, every fraction stands taller than a line of text), and the variable
//! table fits the window, at a desktop and at a narrow width. The page itself carries no script
//! (the probe is added to a copy); it names its interfaces and platforms.
//!
//! Without a browser the test says so and passes, unless CI is set: then it fails.

mod common;

use lugre_servo::package::{CONTROLLER, PLANT};
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::Command;

const BROWSERS: [&str; 3] = [
    "chromium-headless-shell",
    "chromium",
    "chrome-headless-shell",
];

/// Measures the page once laid out and writes the figures into the DOM, which
/// `--dump-dom` prints.
const PROBE: &str = r#"<script>
const maths = [...document.querySelectorAll("math")];
const em = parseFloat(getComputedStyle(document.body).fontSize);
const fracs = [...document.querySelectorAll("mfrac")].map(f => f.getBoundingClientRect().height);
const table = document.querySelector("table.variables").getBoundingClientRect();
const figures = {
  maths: maths.length,
  mathml: maths.filter(m => m instanceof MathMLElement).length,
  sized: maths.filter(m => { const b = m.getBoundingClientRect(); return b.width > 0 && b.height > 0; }).length,
  overflowing: maths.filter(m => m.scrollWidth > m.clientWidth + 1).length,
  fracs: fracs.length,
  tall_fracs: fracs.filter(h => h > 1.5 * em).length,
  table_right: table.right,
  viewport: document.documentElement.clientWidth,
  page_width: document.documentElement.scrollWidth,
};
document.body.insertAdjacentHTML("beforeend",
  "<pre id=probe>" + Object.entries(figures).map(([k, v]) => k + "=" + v).join(" ") + "</pre>");
</script>"#;

fn browser() -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    BROWSERS.iter().find_map(|name| {
        std::env::split_paths(&path)
            .map(|d| d.join(name))
            .find(|p| p.is_file())
    })
}

fn ci() -> bool {
    std::env::var("CI").is_ok_and(|v| !v.is_empty() && v != "false" && v != "0")
}

fn page(archive: &Path) -> String {
    let mut zip = zip::ZipArchive::new(std::fs::File::open(archive).unwrap()).unwrap();
    let mut html = String::new();
    zip.by_name("documentation/index.html")
        .expect("documentation/index.html in the archive")
        .read_to_string(&mut html)
        .unwrap();
    html
}

/// The probe's figures for `html` laid out in a window `width` pixels wide.
fn measure(browser: &Path, html: &str, width: u32, name: &str) -> Vec<(String, f64)> {
    let dir = std::env::temp_dir().join(format!("lugre-doc-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join(format!("{name}-{width}.html"));
    std::fs::write(&file, html.replace("</body>", &format!("{PROBE}\n</body>"))).unwrap();
    let out = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--hide-scrollbars",
            &format!("--window-size={width},900"),
            "--dump-dom",
        ])
        .arg(format!("file://{}", file.display()))
        .output()
        .expect("running the browser");
    let dom = String::from_utf8_lossy(&out.stdout);
    let probe = dom
        .split("<pre id=\"probe\">")
        .nth(1)
        .and_then(|s| s.split("</pre>").next())
        .unwrap_or_else(|| {
            panic!(
                "{name}: no probe in the browser's DOM; stderr: {}",
                String::from_utf8_lossy(&out.stderr)
            )
        });
    probe
        .split_whitespace()
        .map(|kv| {
            let (k, v) = kv.split_once('=').unwrap();
            (k.to_owned(), v.parse().unwrap_or(f64::NAN))
        })
        .collect()
}

#[test]
fn every_archives_documentation_renders_its_equations_as_mathml_and_fits_the_page() {
    let Some(browser) = browser() else {
        assert!(
            !ci(),
            "CI is set but no headless Chromium is on PATH ({BROWSERS:?}): scripts/setup.sh \
             installs Debian's chromium-headless-shell"
        );
        eprintln!(
            "SKIPPED: no headless Chromium on PATH ({BROWSERS:?}); scripts/setup.sh installs \
             chromium-headless-shell (with CI set this fails)"
        );
        return;
    };
    let dir = common::fmu_dir();
    for (spec, fractions) in [(&PLANT, 4.0), (&CONTROLLER, 10.0)] {
        for (folder, standard) in [(dir.clone(), "FMI 2.0"), (dir.join("3.0"), "FMI 3.0")] {
            let name = format!("{} {standard}", spec.model_identifier());
            let html = page(&folder.join(spec.archive_name()));
            assert!(
                !html.contains("<script"),
                "{name}: the page needs no script"
            );
            assert!(
                !html.contains("<pre>"),
                "{name}: equations as MathML, not preformatted text"
            );
            assert!(
                html.contains(&format!("{standard} co-simulation and model exchange")),
                "{name}: the interfaces"
            );
            assert!(html.contains("<h2>Platforms</h2>"), "{name}: the platforms");
            assert!(
                html.contains("binaries/"),
                "{name}: the platforms' binaries"
            );
            for width in [1280, 700] {
                let f = measure(&browser, &html, width, &name.replace(' ', "_"));
                let get = |k: &str| {
                    f.iter()
                        .find(|(n, _)| n == k)
                        .unwrap_or_else(|| panic!("{name}: {k} in {f:?}"))
                        .1
                };
                let at = format!("{name} at {width} px: {f:?}");
                assert!(get("maths") >= 1.0, "{at}");
                assert_eq!(get("mathml"), get("maths"), "MathML elements: {at}");
                assert_eq!(get("sized"), get("maths"), "every equation laid out: {at}");
                assert!(get("fracs") >= fractions, "{at}");
                assert_eq!(get("tall_fracs"), get("fracs"), "fractions stacked: {at}");
                assert!(
                    get("table_right") <= get("viewport"),
                    "the table fits: {at}"
                );
                assert!(
                    get("page_width") <= get("viewport"),
                    "nothing wider than the window: {at}"
                );
                if width >= 1280 {
                    assert_eq!(
                        get("overflowing"),
                        0.0,
                        "every equation fits the page: {at}"
                    );
                }
            }
        }
    }
}
