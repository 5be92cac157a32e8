//! `crepuscular scenes`: lists the built-in scenes with their description, triangle count,
//! lights and media.

/// Arguments of `scenes`.
#[derive(clap::Args)]
pub struct Args {
    /// Print a JSON array of {"name", "description", "triangles", "lights", "media"} instead.
    #[arg(long)]
    json: bool,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let mut rows = Vec::new();
    for &name in scene::builtin::names() {
        let s = scene::builtin::load(name)?;
        let media = usize::from(s.medium.is_some()) + s.media.len();
        rows.push((
            name,
            s.description.clone(),
            s.triangle_count(),
            s.lights.len(),
            media,
        ));
    }
    if args.json {
        let v: Vec<_> = rows
            .iter()
            .map(|(n, d, t, l, m)| {
                serde_json::json!({"name": n, "description": d, "triangles": t, "lights": l, "media": m})
            })
            .collect();
        out!("{}", serde_json::to_string_pretty(&v)?);
        return Ok(());
    }
    out!(
        "{:<16} {:>9} {:>6} {:>6}  description",
        "name",
        "triangles",
        "lights",
        "media"
    );
    for (n, d, t, l, m) in rows {
        out!("{n:<16} {t:>9} {l:>6} {m:>6}  {d}");
    }
    Ok(())
}
