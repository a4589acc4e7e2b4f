<?xml version="1.0" encoding="UTF-8"?>
<!-- The volume formats volio reads that the system's shared-mime-info has no
     type for: Virvo's own (RVF, XVF, AVF) and Nrrd (.nrrd, detached .nhdr).
     Installed as share/mime/packages/volio.xml; update-mime-database (or the
     package manager's trigger) compiles it. volio.thumbnailer lists them. -->
<mime-info xmlns="http://www.freedesktop.org/standards/shared-mime-info">
  <mime-type type="application/x-virvo-rvf">
    <comment>Virvo raw volume</comment>
    <acronym>RVF</acronym>
    <expanded-acronym>Raw Volume File</expanded-acronym>
    <glob pattern="*.rvf"/>
  </mime-type>
  <mime-type type="application/x-virvo-xvf">
    <comment>Virvo extended volume</comment>
    <acronym>XVF</acronym>
    <expanded-acronym>eXtended Volume File</expanded-acronym>
    <magic priority="60">
      <match type="string" offset="0" value="VIRVO-XVF"/>
      <match type="string" offset="0" value="XVF"/>
    </magic>
    <glob pattern="*.xvf"/>
  </mime-type>
  <mime-type type="application/x-virvo-avf">
    <comment>Virvo ASCII volume</comment>
    <acronym>AVF</acronym>
    <expanded-acronym>ASCII Volume File</expanded-acronym>
    <sub-class-of type="text/plain"/>
    <glob pattern="*.avf"/>
  </mime-type>
  <mime-type type="application/x-nrrd">
    <comment>Nrrd volume</comment>
    <acronym>NRRD</acronym>
    <expanded-acronym>Nearly Raw Raster Data</expanded-acronym>
    <magic priority="60">
      <match type="string" offset="0" value="NRRD000"/>
    </magic>
    <glob pattern="*.nrrd"/>
    <glob pattern="*.nhdr"/>
  </mime-type>
</mime-info>
