#include "dem/vtk_xml_file.hpp"

#include <vtkDataObject.h>
#include <vtkErrorCode.h>
#include <vtkXMLWriter.h>

#include <cerrno>
#include <cstdio>
#include <stdexcept>

#include "common/atomic_file.hpp"
#include "common/write_failure.hpp"

namespace cvd::dem {

void write_vtk_xml(vtkXMLWriter& writer, vtkDataObject* data, const std::string& path) {
  const std::string tmp = path + ".tmp";
  writer.SetFileName(tmp.c_str());
  writer.SetInputData(data);
  writer.SetDataModeToAppended();
  // VTK may return 1 from a write the disk cut short; its error code says so.
  errno = 0;
  if (writer.Write() != 1 || writer.GetErrorCode() != vtkErrorCode::NoError) {
    const int err = writer.GetErrorCode() == vtkErrorCode::OutOfDiskSpaceError ? ENOSPC : errno;
    std::remove(tmp.c_str());
    throw std::runtime_error(write_failure(tmp, err));
  }
  commit_temporary(tmp, path);
}

}  // namespace cvd::dem
