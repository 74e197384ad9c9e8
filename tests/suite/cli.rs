//! The comb binary: exit codes (0 ok, 2 bad input, 1 other), help texts, and no output left behind by a failed command.

use super::{comb, groom_path, stderr, write};

#[test]
fn check_and_schema_succeed() {
    let o = comb(&["check"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("strands:   25600"), "{out}");
    assert!(out.contains("estimated GPU memory"), "{out}");
    let o = comb(&["schema", "--json"]);
    assert!(o.status.success());
    let rows: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(rows.as_array().unwrap().len() > 40);
    for f in ["normal.ron", "curly.ron", "long.ron", "long_curly.ron", "hairball.ron"] {
        let o = comb(&["check", groom_path(f).to_str().unwrap()]);
        assert!(o.status.success(), "{f}: {}", stderr(&o));
    }
}

#[test]
fn bad_input_exits_2_with_a_located_message_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let bad = write(
        dir.path(),
        "bad.ron",
        "(\n    version: 1,\n    strands: (vertices: 99),\n)\n",
    );
    let out = dir.path().join("out.guides");
    let usd = dir.path().join("out.usda");
    for args in [
        vec!["bake", bad.to_str().unwrap(), "-o", out.to_str().unwrap()],
        vec!["export-usd", bad.to_str().unwrap(), "-o", usd.to_str().unwrap()],
        vec!["check", bad.to_str().unwrap()],
    ] {
        let o = comb(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let e = stderr(&o);
        assert!(
            e.contains("bad.ron:3:") && e.contains("strands.vertices = 99") && e.contains("2 ..= 64"),
            "{e}"
        );
    }
    assert!(!out.exists() && !usd.exists());
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        1,
        "only bad.ron remains"
    );
}

#[test]
fn a_failed_command_leaves_an_existing_output_untouched() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("keep.guides");
    std::fs::write(&out, b"previous contents").unwrap();
    let o = comb(&["bake", "--set", "strands.radius=9", "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(std::fs::read(&out).unwrap(), b"previous contents");
}

#[test]
fn usage_errors_exit_2_and_output_failures_exit_1() {
    assert_eq!(comb(&["bake"]).status.code(), Some(2), "missing -o");
    assert_eq!(comb(&["frobnicate"]).status.code(), Some(2));
    assert_eq!(comb(&["check", "/no/such/file.ron"]).status.code(), Some(2));
    let dir = tempfile::tempdir().unwrap();
    let file = write(dir.path(), "a-file", "x");
    let target = file.join("out.guides");
    let o = comb(&["bake", "-o", target.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("a-file"), "{}", stderr(&o));
    // Missing output directories are created.
    let nested = dir.path().join("new/dir/out.guides");
    assert!(comb(&["bake", "-o", nested.to_str().unwrap()]).status.success());
    assert!(nested.exists());
}

#[test]
fn docs_schema_md_is_current() {
    let generated = comb::cli::schema_markdown();
    let path = super::repo().join("docs/schema.md");
    if std::env::var_os("COMB_REFRESH_DOCS").is_some() {
        std::fs::write(&path, &generated).unwrap();
    }
    let on_disk = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        on_disk == generated,
        "docs/schema.md is stale: run COMB_REFRESH_DOCS=1 cargo test docs_schema"
    );
}

#[test]
fn help_texts_describe_every_subcommand() {
    let o = comb(&["--help"]);
    let help = String::from_utf8_lossy(&o.stdout);
    for sub in ["schema", "check", "bake", "export-usd"] {
        assert!(help.contains(sub), "{help}");
    }
    let o = comb(&["bake", "--help"]);
    let help = String::from_utf8_lossy(&o.stdout);
    assert!(
        help.contains("--set") && help.contains("--strands") && help.contains("embedded default groom"),
        "{help}"
    );
}

#[test]
fn bake_writes_a_deterministic_file_and_strands() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b, s) = (
        dir.path().join("a.guides"),
        dir.path().join("b.guides"),
        dir.path().join("s.guides"),
    );
    let groom = groom_path("hairball.ron");
    for out in [&a, &b] {
        let o = comb(&[
            "bake",
            groom.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--strands",
            s.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    let strands = comb::groom::baked::read(&s).unwrap();
    assert_eq!(strands.guides.count(), 25_600);
    assert_eq!(strands.guides.control_points, 20);
    // A baked file is accepted wherever a groom is.
    let o = comb(&["check", a.to_str().unwrap()]);
    assert!(o.status.success() && String::from_utf8_lossy(&o.stdout).contains("baked guides"));
}
