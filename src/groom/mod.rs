//! The asset side of comb, with no GPU, window or command line: groom file in, validated settings, scalp mesh, hair map and baked guides out.

pub mod animation;
pub mod baked;
pub mod bind;
pub mod blend;
pub mod color;
pub mod error;
pub mod guides;
pub mod hairmap;
pub mod import;
pub mod keys;
pub mod load;
pub mod material;
pub mod mesh;
pub mod node_animation;
pub mod outputs;
pub mod placement;
pub mod read;
pub mod rng;
pub mod schema;
pub mod style;

pub use error::{GroomError, Result};
pub use guides::GuideSet;
pub use load::{LoadedGroom, Origin, Set};
pub use schema::Groom;

use std::path::{Path, PathBuf};

/// Everything baking produces from a groom: the settings, the scalp and the guides.
#[derive(Clone, Debug)]
pub struct Scene {
    /// The validated groom and where it came from.
    pub loaded: LoadedGroom,
    /// The scalp mesh in world space.
    pub mesh: mesh::Mesh,
    /// The baked guides.
    pub guides: GuideSet,
    /// What an import found (None for generated guides and baked files).
    pub import: Option<import::Report>,
    /// What styling did (None when no bake-time stage is on, and for baked files).
    pub style: Option<style::Report>,
}

/// Load the scalp mesh a groom names: glTF, or a USD stage's Mesh (`scalp.prim`).
pub fn load_mesh(loaded: &LoadedGroom) -> Result<mesh::Mesh> {
    let scalp = &loaded.groom.scalp;
    if import::usd_mesh::is_usd(&scalp.mesh) {
        let (path, name) = usd_scalp(loaded)?;
        if !matches!(scalp.animation.as_str(), "first" | "none") {
            return Err(GroomError::Mesh {
                path: name,
                message: format!(
                    "scalp.animation = \"{}\" picks a glTF node animation, but the scalp is a USD stage (only a glTF scalp's animation is played; use `first` or `none`)",
                    scalp.animation
                ),
            });
        }
        return import::usd_mesh::load(&path, &name, scalp.prim.as_deref(), scalp.use_material);
    }
    let (bytes, name, base) = scalp_file(loaded)?;
    mesh::load_gltf_animated(&bytes, &name, base.as_deref(), scalp.use_material, &scalp.animation)
}

/// The size the scalp mesh a groom names expands to, read and checked as [`load_mesh`] does but not copied: what the
/// memory estimate needs before anything large is allocated.
pub fn scalp_size(loaded: &LoadedGroom) -> Result<mesh::MeshSize> {
    if import::usd_mesh::is_usd(&loaded.groom.scalp.mesh) {
        let (path, name) = usd_scalp(loaded)?;
        return import::usd_mesh::measure(&path, &name, loaded.groom.scalp.prim.as_deref());
    }
    let (bytes, name, base) = scalp_file(loaded)?;
    mesh::measure_gltf(&bytes, &name, base.as_deref())
}

/// A USD scalp's path (the USD reader opens it itself) and its name in errors, checked first: a regular file within the
/// mesh cap, not a Git LFS pointer, not the embedded groom's.
fn usd_scalp(loaded: &LoadedGroom) -> Result<(PathBuf, String)> {
    let path = &loaded.groom.scalp.mesh;
    let name = loaded.origin.asset_name(path);
    let err = |message: String| GroomError::Mesh {
        path: name.clone(),
        message,
    };
    let Some(file) = loaded.origin.resolve(path) else {
        return Err(err(
            "the embedded groom reads only its bundled glTF scalp: save the groom to a file first".into(),
        ));
    };
    let meta = std::fs::metadata(&file).map_err(|e| err(format!("cannot read scalp.mesh: {e}")))?;
    if let Some(kind) = read::not_regular(&meta) {
        return Err(err(format!("cannot read scalp.mesh: it is {kind}, not a regular file")));
    }
    if meta.len() > read::MAX_MESH_BYTES {
        return Err(err(format!(
            "cannot read scalp.mesh: {} bytes is past the {}-byte limit",
            meta.len(),
            read::MAX_MESH_BYTES
        )));
    }
    if let Some(pointer) = read::head(&file, 1025).ok().and_then(|h| read::lfs_pointer(&h)) {
        return Err(err(format!("scalp.mesh: {pointer}")));
    }
    Ok((file, name))
}

/// The scalp mesh's bytes, its name in errors and its folder (external buffers resolve there).
fn scalp_file(loaded: &LoadedGroom) -> Result<(Vec<u8>, String, Option<PathBuf>)> {
    let path = &loaded.groom.scalp.mesh;
    let name = loaded.origin.asset_name(path);
    let bytes = loaded
        .origin
        .read_asset(path, read::MAX_MESH_BYTES)
        .map_err(|e| GroomError::Mesh {
            path: name.clone(),
            message: format!("cannot read scalp.mesh: {e}"),
        })?;
    let base = loaded.origin.resolve(path).map(|p| read::folder_of(&p));
    Ok((bytes, name, base))
}

/// Load the hair map a groom names, if any.
pub fn load_hair_map(loaded: &LoadedGroom) -> Result<Option<hairmap::HairMap>> {
    let Some(path) = &loaded.groom.scalp.hair_map else {
        return Ok(None);
    };
    let name = loaded.origin.asset_name(path);
    let bytes = loaded
        .origin
        .read_asset(path, read::MAX_HAIR_MAP_BYTES)
        .map_err(|e| GroomError::HairMap {
            path: name.clone(),
            message: format!("cannot read scalp.hair_map: {e}"),
        })?;
    if let Some(pointer) = read::lfs_pointer(&bytes) {
        return Err(GroomError::HairMap {
            path: name,
            message: format!("scalp.hair_map: {pointer}"),
        });
    }
    hairmap::HairMap::decode(&bytes, &name).map(Some)
}

/// Place and grow the guides of a groom on its mesh and hair map (`file` names the groom in errors).
pub fn bake_guides(
    groom: &Groom,
    mesh: &mesh::Mesh,
    hair_map: Option<&hairmap::HairMap>,
    file: &str,
) -> Result<GuideSet> {
    let roots = placement::place(
        mesh,
        hair_map,
        groom.guides.count as usize,
        groom.strands.max_length,
        groom.guides.seed,
        file,
    )?;
    Ok(guides::build(roots, groom.guides.control_points))
}

/// Load assets and bake guides for a loaded groom: grown on the scalp, or imported from `guides.source` and bound to it;
/// then styled (length, comb, gravity, collision: [`style`]).
pub fn bake(loaded: LoadedGroom) -> Result<Scene> {
    let mesh = load_mesh(&loaded)?;
    let hair_map = load_hair_map(&loaded)?;
    let (mut guides, import) = if loaded.groom.guides.source.is_some() {
        let (g, report) = import::guides(&loaded.groom, &loaded.origin, &mesh, hair_map.as_ref())?;
        (g, Some(report))
    } else {
        (
            bake_guides(&loaded.groom, &mesh, hair_map.as_ref(), &loaded.origin.display_name())?,
            None,
        )
    };
    let style = style::any(&loaded.groom).then(|| style::style(&loaded.groom, &mut guides, &mesh));
    place_blend(&loaded, &mesh, hair_map.as_ref(), &mut guides)?;
    Ok(Scene {
        loaded,
        mesh,
        guides,
        import,
        style,
    })
}

/// In blend mode, place every strand's root over the scalp and bind it to its guides ([`blend`]).
pub fn place_blend(
    loaded: &LoadedGroom,
    mesh: &mesh::Mesh,
    hair_map: Option<&hairmap::HairMap>,
    guides: &mut GuideSet,
) -> Result<()> {
    let g = &loaded.groom;
    guides.blend = None;
    if g.strands.mode == schema::StrandMode::Blend && g.strands.per_guide > 0 {
        let count = guides.count() * g.strands.per_guide as usize;
        guides.blend = Some(Box::new(blend::roots(
            guides,
            mesh,
            hair_map,
            count,
            g.guides.seed,
            &loaded.origin.display_name(),
        )?));
    }
    Ok(())
}

/// The baked-file form of a scene.
pub fn to_baked(scene: &Scene) -> baked::Baked {
    let origin = match &scene.loaded.origin {
        Origin::File(p) => std::fs::canonicalize(p)
            .unwrap_or_else(|_| p.clone())
            .display()
            .to_string(),
        Origin::Embedded => String::new(),
    };
    baked::Baked {
        guides: scene.guides.clone(),
        groom_ron: load::to_ron(&scene.loaded.groom),
        origin,
    }
}

/// True when two grooms bake to the same guides: the guide section, the bake-time styling
/// sections, the scalp mesh and hair map paths and the maximum length agree (a baked file's guides stay valid; the
/// viewer re-bakes only when this is false).
pub fn same_guides(a: &Groom, b: &Groom) -> bool {
    a.guides == b.guides
        && (&a.length, &a.comb, &a.gravity, &a.collision) == (&b.length, &b.comb, &b.gravity, &b.collision)
        && a.scalp.mesh == b.scalp.mesh
        && a.scalp.prim == b.scalp.prim
        // The mesh is loaded with its animation.
        && a.scalp.animation == b.scalp.animation
        && a.scalp.hair_map == b.scalp.hair_map
        && a.strands.max_length == b.strands.max_length
        // Blend mode places a root per strand at bake.
        && a.strands.mode == b.strands.mode
        && (a.strands.mode == schema::StrandMode::Clump || a.strands.per_guide == b.strands.per_guide)
        // Imported curves without widths or colours take these from the groom.
        && (a.guides.source.is_none() || (a.strands.radius == b.strands.radius && a.strands.color == b.strands.color))
}

/// What a path given on the command line turned out to be.
#[derive(Clone, Debug)]
pub enum Input {
    /// A groom, loaded and validated, not yet baked.
    Groom(LoadedGroom),
    /// A baked file: its groom (validated, with overrides) and its guides (boxed: the larger part, moved whole).
    Baked(LoadedGroom, Box<GuideSet>),
}

impl Input {
    /// The groom either way.
    pub fn groom(&self) -> &LoadedGroom {
        match self {
            Input::Groom(g) | Input::Baked(g, _) => g,
        }
    }

    /// The groom either way, to change before baking (a command-line flag that adds a layer).
    pub fn groom_mut(&mut self) -> &mut LoadedGroom {
        match self {
            Input::Groom(g) | Input::Baked(g, _) => g,
        }
    }

    /// Guides the input holds (a baked file's own) or will bake.
    pub fn guide_count(&self) -> usize {
        match self {
            // An imported file's count is known once it is read; the estimate before it takes guides.count.
            Input::Groom(g) => g.groom.guides.count as usize,
            Input::Baked(_, set) => set.count(),
        }
    }
}

/// Open a groom file or a baked file (told apart by the magic), or the embedded default groom when `path` is None.
///
/// Only regular files are read, each once: a baked file's header is checked against its length before its body is
/// read ([`baked::read`]); a groom is read whole up to [`read::MAX_GROOM_BYTES`].
pub fn open(path: Option<&Path>, overrides: &[String]) -> Result<Input> {
    let Some(path) = path else {
        return load::load_default(overrides).map(Input::Groom);
    };
    let read_err = |source| GroomError::Read {
        path: path.to_path_buf(),
        source,
    };
    if baked::is_baked(&read::head(path, 8).map_err(read_err)?) {
        let baked = baked::read(path)?;
        let origin = if baked.origin.is_empty() {
            Origin::Embedded
        } else {
            Origin::File(PathBuf::from(&baked.origin))
        };
        // Errors in the embedded groom name the baked file (which the user has), not the groom it was baked from.
        let groom = load::load_text_named(&baked.groom_ron, origin, overrides, Some(&name_of(path)))?;
        // Overrides that change what the guides are made of invalidate them: re-bake.
        let baked_groom = load::parse(&baked.groom_ron, &name_of(path))?;
        return Ok(if same_guides(&groom.groom, &baked_groom) {
            Input::Baked(groom, Box::new(baked.guides))
        } else {
            Input::Groom(groom)
        });
    }
    let bytes = read::read_regular(path, read::MAX_GROOM_BYTES).map_err(read_err)?;
    if bytes.is_empty() || bytes.iter().all(|b| b.is_ascii_whitespace()) {
        return Err(GroomError::Syntax {
            file: path.display().to_string(),
            line: 1,
            col: 1,
            message: "the file is empty: neither a groom (RON text) nor a baked guide file (COMBGDS magic)".into(),
        });
    }
    let text = load::utf8(bytes, &path.display().to_string())?;
    load::load_text(&text, Origin::File(path.to_path_buf()), overrides).map(Input::Groom)
}

fn name_of(path: &Path) -> String {
    format!("{} (embedded groom)", path.display())
}

/// Turn any input into a scene: bake a groom, or reuse a baked file's guides.
pub fn scene(input: Input) -> Result<Scene> {
    match input {
        Input::Groom(g) => bake(g),
        Input::Baked(g, mut guides) => {
            let mesh = load_mesh(&g)?;
            if g.groom.strands.mode == schema::StrandMode::Blend {
                place_blend(&g, &mesh, load_hair_map(&g)?.as_ref(), &mut guides)?;
            }
            Ok(Scene {
                loaded: g,
                mesh,
                guides: *guides,
                import: None,
                style: None,
            })
        }
    }
}
