#pragma once
// One VTK XML file (.vtp, .vti) written as every result file is: to a
// temporary name beside it, renamed when complete (common/atomic_file.hpp),
// its arrays in the appended section, and a write the disk cut short
// reported as a failure naming the file, never left looking like a result.
#include <string>

class vtkDataObject;
class vtkXMLWriter;

namespace cvd::dem {

// Writes `data` to `path` with `writer` (a vtkXMLPolyDataWriter for
// vtkPolyData, a vtkXMLImageDataWriter for vtkImageData), configured
// beforehand for anything else (encoding, compression).
// Throws std::runtime_error (common/write_failure.hpp) when it cannot.
void write_vtk_xml(vtkXMLWriter& writer, vtkDataObject* data, const std::string& path);

}  // namespace cvd::dem
