//! `Bond_Damage` output: the bonds as line cells of a VTK PolyData file per frame, plus a
//! ParaView collection (`.pvd`) that puts the frames on one time axis.
//!
//! Exodus has no place for per-bond values (Peridigm cannot write its `Bond_Damage` bond field
//! at all, spec §3.10), so `<Output Filename>_bonds.pvd` and `<Output Filename>_bonds/NNNNNN.vtp`
//! sit beside the Exodus file. Each physical bond is one line between the current positions of
//! its points, carrying `Bond_Damage` = the larger damage of its two copies (the copies break
//! independently, spec §4) and `Bond_Stretch`. The VTP files are XML with one appended raw
//! little-endian block (UInt64 headers), which VTK and ParaView read without extra libraries.
use std::io::Write;
use std::path::{Path, PathBuf};

use bevy_ecs::world::World;
use components::bonds::{BondDamage, BondFamily, NO_REVERSE};
use components::point::Kinematics;

use super::OutputError;

/// The bond files of one output stream.
pub struct BondOutput {
    dir: PathBuf,
    pvd: PathBuf,
    /// (time, file name relative to the `.pvd`) of every frame written.
    frames: Vec<(f64, String)>,
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> OutputError + '_ {
    move |source| OutputError::Io {
        path: path.to_path_buf(),
        source,
    }
}

impl BondOutput {
    /// Bond files beside `exodus_path` (`name_bonds.pvd`, `name_bonds/`). With `keep` frames
    /// of an earlier run (a restart), the collection keeps its first `keep` entries.
    ///
    /// # Errors
    /// The directory cannot be created.
    pub fn create(exodus_path: &Path, keep: usize) -> Result<Self, OutputError> {
        let stem = exodus_path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "dump".into());
        let parent = exodus_path.parent().unwrap_or(Path::new("."));
        let dir = parent.join(format!("{stem}_bonds"));
        let pvd = parent.join(format!("{stem}_bonds.pvd"));
        std::fs::create_dir_all(&dir).map_err(io_err(&dir))?;
        let mut frames = Vec::new();
        if keep > 0
            && let Ok(text) = std::fs::read_to_string(&pvd)
        {
            frames = parse_collection(&text);
            frames.truncate(keep);
        }
        Ok(BondOutput { dir, pvd, frames })
    }

    /// The collection file.
    pub fn pvd_path(&self) -> &Path {
        &self.pvd
    }

    /// Writes the bonds of `world`'s current state as the next frame, at time `t`.
    ///
    /// # Errors
    /// A file cannot be written.
    pub fn write(&mut self, world: &World, t: f64) -> Result<(), OutputError> {
        let bonds = world.resource::<BondFamily>();
        let damage = world.resource::<BondDamage>();
        let kin = world.resource::<Kinematics>();
        let name = format!("{:06}.vtp", self.frames.len());
        let path = self.dir.join(&name);
        let bytes = polydata(bonds, &damage.np1_values(), &kin.current);
        std::fs::write(&path, bytes).map_err(io_err(&path))?;
        let dir_name = self
            .dir
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        self.frames.push((t, format!("{dir_name}/{name}")));
        // Written whole and renamed, so a reader never sees half a collection.
        let tmp = self.pvd.with_extension("pvd.tmp");
        let mut f = std::fs::File::create(&tmp).map_err(io_err(&tmp))?;
        f.write_all(collection(&self.frames).as_bytes())
            .map_err(io_err(&tmp))?;
        drop(f);
        std::fs::rename(&tmp, &self.pvd).map_err(io_err(&self.pvd))?;
        Ok(())
    }
}

/// Each physical bond once: (i, j, bond index on i's side, the reverse copy if any). Without
/// a reverse index (the pair-force path's compact layout, `material::pair_force::compact`,
/// whose families are symmetric with equal damage at both copies) every bond has its copy,
/// and the copy's own index is not needed: i's side is written.
fn physical_bonds(
    bonds: &BondFamily,
) -> impl Iterator<Item = (usize, usize, usize, Option<usize>)> + '_ {
    (0..bonds.n_points()).flat_map(move |i| {
        bonds.range(i).filter_map(move |b| {
            let j = bonds.neighbors[b] as usize;
            let rev = bonds.reverse.get(b).copied().unwrap_or(b as u32);
            let rev = (rev != NO_REVERSE).then_some(rev as usize);
            // A two-sided bond is written from its lower-numbered end.
            (rev.is_none() || i < j).then_some((i, j, b, rev))
        })
    })
}

/// The VTP document of one frame.
pub fn polydata(bonds: &BondFamily, d: &[f64], y: &[components::DVec3]) -> Vec<u8> {
    let n = y.len();
    let mut connectivity: Vec<i64> = Vec::new();
    let mut damage: Vec<f64> = Vec::new();
    let mut stretch: Vec<f64> = Vec::new();
    for (i, j, b, rev) in physical_bonds(bonds) {
        connectivity.push(i as i64);
        connectivity.push(j as i64);
        damage.push(rev.map_or(d[b], |r| d[b].max(d[r])));
        let zeta = bonds.length[b];
        stretch.push(((y[j] - y[i]).length() - zeta) / zeta);
    }
    let lines = damage.len();
    let offsets: Vec<i64> = (1..=lines as i64).map(|k| 2 * k).collect();
    let points: Vec<f64> = y.iter().flat_map(|p| [p.x, p.y, p.z]).collect();

    let mut blocks: Vec<Vec<u8>> = Vec::new();
    let f64s = |v: &[f64]| v.iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>();
    let i64s = |v: &[i64]| v.iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>();
    blocks.push(f64s(&points));
    blocks.push(i64s(&connectivity));
    blocks.push(i64s(&offsets));
    blocks.push(f64s(&damage));
    blocks.push(f64s(&stretch));
    let mut offset = 0usize;
    let mut at = Vec::new();
    for blk in &blocks {
        at.push(offset);
        offset += 8 + blk.len();
    }
    let header = format!(
        r#"<?xml version="1.0"?>
<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian" header_type="UInt64">
  <PolyData>
    <Piece NumberOfPoints="{n}" NumberOfVerts="0" NumberOfLines="{lines}" NumberOfStrips="0" NumberOfPolys="0">
      <Points>
        <DataArray type="Float64" Name="Points" NumberOfComponents="3" format="appended" offset="{}"/>
      </Points>
      <Lines>
        <DataArray type="Int64" Name="connectivity" format="appended" offset="{}"/>
        <DataArray type="Int64" Name="offsets" format="appended" offset="{}"/>
      </Lines>
      <CellData Scalars="Bond_Damage">
        <DataArray type="Float64" Name="Bond_Damage" format="appended" offset="{}"/>
        <DataArray type="Float64" Name="Bond_Stretch" format="appended" offset="{}"/>
      </CellData>
    </Piece>
  </PolyData>
  <AppendedData encoding="raw">
   _"#,
        at[0], at[1], at[2], at[3], at[4]
    );
    let mut out = header.into_bytes();
    for blk in &blocks {
        out.extend_from_slice(&(blk.len() as u64).to_le_bytes());
        out.extend_from_slice(blk);
    }
    out.extend_from_slice(b"\n  </AppendedData>\n</VTKFile>\n");
    out
}

fn collection(frames: &[(f64, String)]) -> String {
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n",
    );
    for (t, file) in frames {
        s.push_str(&format!(
            "    <DataSet timestep=\"{t:e}\" group=\"\" part=\"0\" file=\"{file}\"/>\n"
        ));
    }
    s.push_str("  </Collection>\n</VTKFile>\n");
    s
}

/// The (time, file) entries of a collection this module wrote.
fn parse_collection(text: &str) -> Vec<(f64, String)> {
    let attr = |line: &str, key: &str| -> Option<String> {
        let start = line.find(&format!("{key}=\""))? + key.len() + 2;
        let end = start + line[start..].find('"')?;
        Some(line[start..end].to_string())
    };
    text.lines()
        .filter(|l| l.contains("<DataSet"))
        .filter_map(|l| {
            let t = attr(l, "timestep")?.parse().ok()?;
            Some((t, attr(l, "file")?))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use components::DVec3;

    #[test]
    fn each_physical_bond_is_one_line_with_the_larger_damage_of_its_copies() {
        let x = vec![DVec3::ZERO, DVec3::X, DVec3::Y];
        // 0–1 two-sided, 0→2 one-sided.
        let bonds = BondFamily::from_lists(&[vec![1, 2], vec![0], vec![]], &x);
        let lines: Vec<(usize, usize)> = physical_bonds(&bonds).map(|(i, j, ..)| (i, j)).collect();
        assert_eq!(lines, vec![(0, 1), (0, 2)]);
        // Copy 1→0 broken only: the line shows it broken.
        let doc = polydata(&bonds, &[0.0, 0.0, 1.0], &x);
        let text = String::from_utf8_lossy(&doc);
        assert!(text.contains("NumberOfLines=\"2\""));
        let data = &doc[doc.windows(4).position(|w| w == b"   _").unwrap() + 4..];
        // Blocks: points (72 B), connectivity (32 B), offsets (16 B), damage (16 B).
        let damage_at = (8 + 72) + (8 + 32) + (8 + 16) + 8;
        let d0 = f64::from_le_bytes(data[damage_at..damage_at + 8].try_into().unwrap());
        let d1 = f64::from_le_bytes(data[damage_at + 8..damage_at + 16].try_into().unwrap());
        assert_eq!((d0, d1), (1.0, 0.0));
    }

    #[test]
    fn collection_round_trips() {
        let frames = vec![
            (0.0, "a/000000.vtp".to_string()),
            (1.5e-3, "a/000001.vtp".into()),
        ];
        assert_eq!(parse_collection(&collection(&frames)), frames);
    }
}
